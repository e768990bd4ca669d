// libFuzzer: snapshot import (DeserializeSnapshot) on any bytes: a clear
// status or a session, never a crash, a hang or an allocation the bytes
// do not hold (ASan's allocation limit catches those); and a snapshot that
// imports serialises back to the same bytes.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "hairsim/sim/snapshot.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  hairsim::HairModel model;
  hairsim::HairState state;
  if (hairsim::DeserializeSnapshot(bytes, &model, &state).ok() &&
      hairsim::SerializeSnapshot(model, state) != bytes)
    std::abort();  // a snapshot round-trips exactly
  return 0;
}
