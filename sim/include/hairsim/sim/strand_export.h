// The state's hair as a StrandSet for a hair file (hair_file.h): every
// rendered strand, or each wisp's global skeleton. Metres, +Y up.
#pragma once

#include <cstddef>

#include "hairsim/sim/hair_file.h"

namespace hairsim {

struct HairModel;
struct HairState;
class ThreadPool;

enum class StrandSource {
  kRendered,   // BuildStrandGeometry's curves; thickness: the strand's diameter, colour: its albedo
  kSkeletons,  // the global nodes of each wisp; thickness: the wisp's diameter at the node
};

// Points ExportStrandSet gives for the model: what a caller checks against
// its size limits before building it. subdivisions as BuildStrandGeometry's.
size_t ExportedPointCount(const HairModel& model, StrandSource source, int subdivisions);

void ExportStrandSet(const HairModel& model, const HairState& state, StrandSource source,
                     int subdivisions, ThreadPool* pool, StrandSet* out);

}  // namespace hairsim
