// A batch job's spec from the YAML (or JSON) file `hairctl batch` takes:
// the fields of hairsim.v1.JobSpec by their proto names (or JSON names),
// enums by name. One addition: session.groom.file.path names a hair file
// (relative to the spec's directory) whose bytes become file.data.
#pragma once

#include <string>

#include "hairsim/v1/hairsim.pb.h"

namespace hairsim {

// False with *error naming the line or field when `text` is not a spec.
// `dir`: where a groom file's relative path starts.
bool JobSpecFromYaml(const std::string& text, const std::string& dir, v1::JobSpec* out,
                     std::string* error);

}  // namespace hairsim
