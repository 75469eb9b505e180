// Publication of the processed elevation map as immutable snapshots (thesis ch. 2 ->
// ch. 3-5: the planner's terrain query and, later, the control loop's touch-down
// normals).
//
// Contract:
// - One writer (the perception thread in real time; the control thread between ticks in
//   lock-step) calls Publish() after each MapProcessor::Process. Publish copies the
//   processed layers into a snapshot slot preallocated by Configure and hands it over
//   to every reader; it never waits for a reader, never allocates, never throws.
// - Two readers, each used by one thread only: planner() (the planner thread in real
//   time; in lock-step the control thread, which runs the planner between ticks) and
//   control() (the control thread). MapReader::Acquire() takes the newest snapshot
//   without waiting, locking or allocating (one common::TripleBuffer per reader, so a
//   slow reader never holds the writer or the other reader). The snapshot a reader got
//   stays unchanged until that reader's next Acquire().
// - A snapshot holds, in the layout of perception::SubmapLayers (row = x index, column =
//   y index, element (i, j) = global cell (min_index_x + i, min_index_y + j)):
//   observed, known, elevation [m], variance [m^2], normal_x/y/z, score, binary; the
//   other layers of SubmapLayers stay empty. The geometry (min index, size, resolution),
//   the stamp of the newest depth frame fused before the processing, a sequence number
//   (1, 2, ... per Publish) and the processing config (the unsafe-cell search reads it)
//   come with it.
//
// Lifecycle: Configure() allocates every slot (6 x the layers, about 0.7 MB each for
// the default 3 x 3 m, 2 cm submap) and throws std::invalid_argument for empty
// geometry; Publish() and Acquire() are real-time safe.
#pragma once

#include <cstdint>

#include "common/triple_buffer.h"
#include "perception/map_processing.h"

namespace stride::app {

struct MapSnapshot {
  std::uint64_t sequence = 0;              // 1, 2, ... per publication; 0: nothing published yet
  double map_stamp_s = 0.0;                // stamp of the newest frame fused into the map [s]
  perception::ProcessStatus status;        // cell counts of the processing
  perception::SubmapLayers layers;         // see above: which layers are filled
  perception::MapProcessingConfig config;  // of the processing (same for every snapshot)
};

// One reader's end of the publication. Not copyable; one thread per reader.
class MapReader {
 public:
  // The newest published snapshot (the one of the previous call if nothing newer came),
  // or null before the first publication. Real-time safe.
  const MapSnapshot* Acquire();
  // The snapshot of the last Acquire() (null if none yet); no handover.
  const MapSnapshot* current() const;

 private:
  friend class MapService;
  common::TripleBuffer<MapSnapshot> buffer_;
};

class MapService {
 public:
  // Sizes every slot for the processor's layers; allocates. `processor` must be
  // configured. Call before any thread uses the service.
  void Configure(const perception::MapProcessor& processor);

  // Copies the processor's newest layers (after Process) into a snapshot for every
  // reader and publishes them. `map_stamp_s`: stamp of the newest fused frame. Returns
  // the snapshot's sequence number. Real-time safe; one writer thread.
  std::uint64_t Publish(const perception::SubmapLayers& layers, const perception::ProcessStatus& status,
                        double map_stamp_s);

  MapReader& planner() { return planner_; }
  MapReader& control() { return control_; }
  std::uint64_t published() const { return sequence_; }  // writer thread (or after it stopped)

 private:
  bool configured_ = false;
  std::uint64_t sequence_ = 0;
  MapReader planner_, control_;
};

}  // namespace stride::app
