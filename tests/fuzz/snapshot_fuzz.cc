// libFuzzer: snapshot import (DeserializeSnapshot) on any bytes: a clear
// status or a session, never a crash, a hang or an allocation the bytes
// do not hold (ASan's allocation limit catches those); and a snapshot that
// imports serialises back to the same bytes, or, from an older version, to
// the current version's bytes of the same session.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "hairsim/sim/snapshot.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  hairsim::HairModel model;
  hairsim::HairState state;
  if (!hairsim::DeserializeSnapshot(bytes, &model, &state).ok()) return 0;
  const std::string now = hairsim::SerializeSnapshot(model, state);
  if (now == bytes) return 0;  // a snapshot of this version round-trips exactly
  if (now.compare(4, 4, bytes, 4, 4) == 0) std::abort();  // same version, other bytes
  // An older one: its current bytes round-trip exactly.
  hairsim::HairModel again_model;
  hairsim::HairState again_state;
  if (!hairsim::DeserializeSnapshot(now, &again_model, &again_state).ok() ||
      hairsim::SerializeSnapshot(again_model, again_state) != now)
    std::abort();
  return 0;
}
