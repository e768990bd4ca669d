// A whole session as bytes: the definitions the model is built from (groom,
// material, body) and the state. The model is rebuilt deterministically from
// its definitions on import, so a snapshot restores the exact session.
#pragma once

#include <string>

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"

namespace hairsim {

std::string SerializeSnapshot(const HairModel& model, const HairState& state);

// Rebuilds the model and restores the state. Every count is checked
// against the bytes that are there before anything is allocated for it,
// so a crafted header cannot make the import reserve what the bytes do
// not hold.
Status DeserializeSnapshot(const std::string& bytes, HairModel* model, HairState* state);

// The groom a snapshot declares, read without building anything (for
// limits on its size before DeserializeSnapshot builds the model). The
// same checks of the header as DeserializeSnapshot's.
Status ReadSnapshotGroom(const std::string& bytes, GroomDef* groom);

// Bytes of the largest snapshot of a session of at most `max_nodes` nodes
// (and kMaxBonds bonds), and an imported groom of at most
// `max_imported_points` strand points (wisps x strands x nodes; 0: none):
// what an importer need accept, and no more.
size_t MaxSnapshotBytes(int64_t max_nodes, int64_t max_imported_points = 0);

}  // namespace hairsim
