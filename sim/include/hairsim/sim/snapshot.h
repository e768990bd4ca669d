// A whole session as bytes: the definitions the model is built from (groom,
// material, body) and the state. The model is rebuilt deterministically from
// its definitions on import, so a snapshot restores the exact session.
#pragma once

#include <string>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"

namespace hairsim {

std::string SerializeSnapshot(const HairModel& model, const HairState& state);
Status DeserializeSnapshot(const std::string& bytes, HairModel* model, HairState* state);

}  // namespace hairsim
