// The contact configuration file (config/estimation/contact.yaml): the estimator's
// thresholds and the gait scheduler's touch-down rules, read strictly (unknown or
// missing keys, values out of range: config::ConfigError naming file:line and key).
// Defaults of both structs equal the shipped file (a test proves it).
// Not real-time safe: configuration happens before the control loop starts.
#pragma once

#include <string>

#include "estimation/contact_estimator.h"
#include "gait/gait_scheduler.h"

namespace stride::estimation {

struct ContactConfig {
  ContactEstimatorConfig estimator;  // section `contact_estimator`
  gait::TouchdownConfig touchdown;   // section `touchdown`
  bool operator==(const ContactConfig&) const = default;
};

ContactConfig LoadContactConfigFile(const std::string& path);
ContactConfig LoadContactConfigString(const std::string& yaml_text, const std::string& source_name);

}  // namespace stride::estimation
