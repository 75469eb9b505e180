#include "app/map_service.h"

#include <stdexcept>

namespace stride::app {
namespace {

using perception::SubmapLayers;

// the layers a snapshot carries: (member, OpenCV type)
struct LayerField {
  cv::Mat SubmapLayers::*member;
  int type;
};
constexpr LayerField kLayers[] = {
    {&SubmapLayers::observed, CV_8U},  {&SubmapLayers::known, CV_8U},     {&SubmapLayers::elevation, CV_32F},
    {&SubmapLayers::variance, CV_32F}, {&SubmapLayers::normal_x, CV_32F}, {&SubmapLayers::normal_y, CV_32F},
    {&SubmapLayers::normal_z, CV_32F}, {&SubmapLayers::score, CV_32F},    {&SubmapLayers::binary, CV_8U},
};

void Allocate(const perception::MapProcessor& processor, MapSnapshot* s) {
  const SubmapLayers& L = processor.layers();
  s->sequence = 0;
  s->config = processor.config();
  s->layers = SubmapLayers{};
  s->layers.size_x = L.size_x;
  s->layers.size_y = L.size_y;
  s->layers.resolution = L.resolution;
  for (const LayerField& f : kLayers) (s->layers.*f.member).create(L.size_x, L.size_y, f.type);
}

// same geometry and types as the slot: copyTo then reuses the slot's memory
bool Fits(const SubmapLayers& from, const SubmapLayers& to) {
  for (const LayerField& f : kLayers) {
    const cv::Mat& a = from.*f.member;
    const cv::Mat& b = to.*f.member;
    if (a.rows != b.rows || a.cols != b.cols || a.type() != b.type() || a.dims != 2) return false;
  }
  return true;
}

void Fill(const SubmapLayers& from, const perception::ProcessStatus& status, double stamp_s, std::uint64_t sequence,
          MapSnapshot* s) {
  SubmapLayers& to = s->layers;
  to.min_index_x = from.min_index_x;
  to.min_index_y = from.min_index_y;
  to.size_x = from.size_x;
  to.size_y = from.size_y;
  to.resolution = from.resolution;
  for (const LayerField& f : kLayers) (from.*f.member).copyTo(to.*f.member);
  s->status = status;
  s->map_stamp_s = stamp_s;
  s->sequence = sequence;
}

}  // namespace

const MapSnapshot* MapReader::Acquire() {
  buffer_.Acquire();
  return current();
}

const MapSnapshot* MapReader::current() const {
  const MapSnapshot& s = buffer_.front();
  return s.sequence == 0 ? nullptr : &s;
}

void MapService::Configure(const perception::MapProcessor& processor) {
  const SubmapLayers& L = processor.layers();
  if (L.size_x <= 0 || L.size_y <= 0 || !(L.resolution > 0.0)) {
    throw std::invalid_argument("MapService::Configure: the map processor is not configured");
  }
  // size the three slots of each buffer: each round sizes the writer's slot and moves it
  // to the reader, so after three rounds every slot is sized and nothing is pending
  for (MapReader* reader : {&planner_, &control_}) {
    for (int round = 0; round < 3; ++round) {
      Allocate(processor, &reader->buffer_.back());
      reader->buffer_.Publish();
      reader->buffer_.Acquire();
    }
  }
  sequence_ = 0;
  configured_ = true;
}

std::uint64_t MapService::Publish(const SubmapLayers& layers, const perception::ProcessStatus& status,
                                  double map_stamp_s) {
  if (!configured_ || !Fits(layers, planner_.buffer_.back().layers)) return 0;
  ++sequence_;
  for (MapReader* reader : {&planner_, &control_}) {
    Fill(layers, status, map_stamp_s, sequence_, &reader->buffer_.back());
    reader->buffer_.Publish();
  }
  return sequence_;
}

}  // namespace stride::app
