// The operator command protocol: every command that parses, and every error naming
// what is wrong.
#include "command/command_protocol.h"

#include <gtest/gtest.h>

#include <string>

namespace stride::command {
namespace {

const std::vector<std::string> kGaits = {"trot", "static_walk", "pace"};
const std::array<double, 3> kLimits = {0.6, 0.3, 0.6};

ParseResult Parse(const std::string& line) { return ParseCommand(line, kGaits, kLimits); }

// the parse fails and the message contains every one of `words`
void ExpectError(const std::string& line, std::initializer_list<const char*> words) {
  const ParseResult r = Parse(line);
  EXPECT_FALSE(r.ok) << "'" << line << "' parsed";
  for (const char* w : words) EXPECT_NE(r.error.find(w), std::string::npos) << "'" << line << "': " << r.error;
}

TEST(CommandProtocol, ParsesEveryVerb) {
  auto r = Parse("stand");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.command.verb, CommandVerb::kStand);

  r = Parse("  walk\tpace  0.2 -0.1 0.5 ");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.command.verb, CommandVerb::kWalk);
  EXPECT_EQ(r.command.gait, 2);
  EXPECT_TRUE(r.command.has_velocity);
  EXPECT_DOUBLE_EQ(r.command.velocity[0], 0.2);
  EXPECT_DOUBLE_EQ(r.command.velocity[1], -0.1);
  EXPECT_DOUBLE_EQ(r.command.velocity[2], 0.5);

  r = Parse("walk static_walk");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.command.gait, 1);
  EXPECT_FALSE(r.command.has_velocity);

  r = Parse("velocity -0.6 0.3 -6e-1");  // the limits themselves are allowed
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.command.verb, CommandVerb::kVelocity);
  EXPECT_DOUBLE_EQ(r.command.velocity[2], -0.6);

  r = Parse("gait trot");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.command.verb, CommandVerb::kGait);
  EXPECT_EQ(r.command.gait, 0);

  EXPECT_EQ(Parse("status").command.verb, CommandVerb::kStatus);
  EXPECT_EQ(Parse("help").command.verb, CommandVerb::kHelp);
  EXPECT_EQ(Parse("recover").command.verb, CommandVerb::kRecover);
  EXPECT_FALSE(Parse("recover now").ok);
}

// recover asks the robot to stand once it is up again
TEST(CommandProtocol, RecoverResolvesToAStand) {
  const OperatorRequest walking{true, 2, {0.3, 0.0, 0.1}};
  const ResolveResult r = ResolveCommand(ParsedCommand{CommandVerb::kRecover}, walking);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.request.walk);
  EXPECT_EQ(r.request.velocity, (std::array<double, 3>{}));
}

TEST(CommandProtocol, ErrorsNameWhatIsWrong) {
  ExpectError("", {"empty command", "walk <gait>"});
  ExpectError("   ", {"empty command"});
  ExpectError("jump 1", {"unknown command 'jump'", "stand", "velocity <vx> <vy> <yaw_rate>"});
  ExpectError("STAND", {"unknown command 'STAND'"});
  ExpectError("stand now", {"'stand' takes no arguments", "got 1"});
  ExpectError("status please", {"'status' takes no arguments"});
  ExpectError("walk", {"'walk' needs a gait", "trot, static_walk, pace"});
  ExpectError("walk gallop 0.1 0 0", {"unknown gait 'gallop'", "known: trot, static_walk, pace"});
  ExpectError("walk trot 0.1", {"0 or 3 numbers", "got 1 numbers"});
  ExpectError("walk trot 0.1 0 0 0", {"got 4 numbers"});
  ExpectError("velocity 0.1 0", {"'velocity' takes 3 numbers", "got 2"});
  ExpectError("velocity", {"got 0"});
  ExpectError("velocity 0.1 zero 0", {"vy 'zero' is not a number"});
  ExpectError("velocity 0.1x 0 0", {"vx '0.1x' is not a number"});
  ExpectError("velocity nan 0 0", {"vx = nan is not a finite number"});
  ExpectError("walk trot 0 inf 0", {"vy = inf is not a finite number"});
  ExpectError("velocity 0 0 1e999", {"yaw_rate = 1e999 is not a finite number"});
  ExpectError("velocity 0.7 0 0", {"vx = 0.7 m/s", "beyond the limit +-0.6 m/s", "command_velocity_limits"});
  ExpectError("walk trot 0 -0.31 0", {"vy = -0.31 m/s", "+-0.3 m/s"});
  ExpectError("velocity 0 0 -1", {"yaw_rate = -1 rad/s", "+-0.6 rad/s"});
  ExpectError("gait", {"'gait' takes one gait name", "known: trot"});
  ExpectError("gait trot pace", {"got 2 arguments"});
  ExpectError("gait gallop", {"unknown gait 'gallop'", "known: trot, static_walk, pace"});
  ExpectError("walk trot " + std::string(300, '0'), {"longer than 256 bytes"});
}

// raw bytes: a NUL inside a number used to end it early ("0.3\0junk" was 0.3) and error
// replies echoed whatever was sent
TEST(CommandProtocol, NonPrintableBytesAreRejectedAndNotEchoed) {
  const std::string nul_in_number("velocity 0.3\0junk 0 0", 22);
  ASSERT_EQ(nul_in_number.size(), 22u);
  ExpectError(nul_in_number, {"byte 13 (0x00) is not printable ASCII"});
  const std::string garbage = "walk tr\x1b[2Jot";
  const ParseResult r = Parse(garbage);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error.find('\x1b'), std::string::npos) << r.error;  // the escape byte is not echoed
  EXPECT_NE(r.error.find("(0x1b)"), std::string::npos) << r.error;
  ExpectError("stand \xc3\xa9", {"byte 7 (0xc3)"});
  EXPECT_TRUE(Parse("walk\ttrot\t0.1 0 0").ok);  // tabs separate words
}

TEST(CommandProtocol, ResolveAgainstWhatTheRobotFollows) {
  const OperatorRequest standing{false, 0, {}};
  const OperatorRequest trotting{true, 0, {0.3, 0.0, 0.1}};
  // walk: absolute; without numbers in place
  auto r = ResolveCommand(Parse("walk pace 0.2 0 0").command, trotting);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.request.walk);
  EXPECT_EQ(r.request.gait, 2);
  EXPECT_DOUBLE_EQ(r.request.velocity[0], 0.2);
  r = ResolveCommand(Parse("walk pace").command, trotting);
  EXPECT_DOUBLE_EQ(r.request.velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(r.request.velocity[2], 0.0);
  // velocity keeps the gait, gait keeps the velocity
  r = ResolveCommand(Parse("velocity 0 0.1 0").command, trotting);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.request.gait, 0);
  EXPECT_DOUBLE_EQ(r.request.velocity[0], 0.0);
  EXPECT_DOUBLE_EQ(r.request.velocity[1], 0.1);
  r = ResolveCommand(Parse("gait static_walk").command, trotting);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.request.gait, 1);
  EXPECT_DOUBLE_EQ(r.request.velocity[0], 0.3);
  // stand stops; velocity / gait while standing are refused with the way out
  r = ResolveCommand(Parse("stand").command, trotting);
  ASSERT_TRUE(r.ok);
  EXPECT_FALSE(r.request.walk);
  EXPECT_DOUBLE_EQ(r.request.velocity[0], 0.0);
  r = ResolveCommand(Parse("velocity 0.1 0 0").command, standing);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("commanded to stand"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("walk <gait>"), std::string::npos) << r.error;
  EXPECT_FALSE(ResolveCommand(Parse("gait trot").command, standing).ok);
}

TEST(CommandProtocol, StatusLineCarriesTheState) {
  ControllerStatus s;
  s.ticks = 1234;
  s.t = 3.0849;
  s.stage = ControllerStage::kLocomotion;
  s.gait_mode = gait::GaitMode::kWalk;
  s.gait = 2;
  s.request = {true, 2, {0.3, 0.0, -0.2}};
  s.source = CommandSource::kLive;
  s.velocity_ramped = {0.15, 0.0, -0.1};
  s.safety_trips = 0;
  s.live_commands_applied = 4;
  TickTimingStatus timing;
  timing.clock_paced = true;
  timing.period = {4000, 2500.04, 2531.26, 3102.5};
  timing.latency = {3998, 18.2, 61.0, 640.75};
  timing.read = {4000, 31.0, 95.5, 2100.0};
  timing.pacing_overruns = 3;
  timing.policy = "SCHED_FIFO";
  timing.priority = 80;
  timing.cpus = 0b1011;
  const std::string line = FormatStatus(s, timing, kGaits, 7, 2);
  for (const char* part : {"ok status ",
                           "t=3.085",
                           "ticks=1234",
                           "stage=locomotion",
                           "mode=walk",
                           "gait=pace",
                           "command=walk",
                           "command_gait=pace",
                           "velocity=0.300,0.000,-0.200",
                           "ramped=0.150,0.000,-0.100",
                           "source=live",
                           "safety=ok",
                           "safety_trips=0",
                           "live_applied=4",
                           "accepted=7",
                           "rejected=2",
                           " pacing=clock",
                           " periods=4000",
                           " period_median_us=2500.0",
                           " period_p99_us=2531.3",
                           " period_max_us=3102.5",
                           " latency_median_us=18.2",
                           " latency_p99_us=61.0",
                           " latency_max_us=640.8",
                           " pacing_overruns=3",
                           " sched=SCHED_FIFO:80",
                           " cpus=0-1,3"}) {
    EXPECT_NE(line.find(part), std::string::npos) << part << " not in: " << line;
  }
  s.safety_latched = true;
  s.safety_reason = "tilt_limit";
  EXPECT_NE(FormatStatus(s, timing, kGaits, 0, 0).find("safety=latched:"), std::string::npos);
  // paced by the robot's states (lock-step): no latency against a slot
  const std::string lockstep = FormatStatus(s, TickTimingStatus{}, kGaits, 0, 0);
  EXPECT_NE(lockstep.find(" pacing=state periods=0"), std::string::npos) << lockstep;
  EXPECT_EQ(lockstep.find("latency_"), std::string::npos) << lockstep;
  EXPECT_NE(lockstep.find(" sched=SCHED_OTHER:0 cpus=none"), std::string::npos) << lockstep;
}

}  // namespace
}  // namespace stride::command
