// Scenes defined once and shared by tests, benchmarks and the demo.
#pragma once

#include "hairsim/sim/model.h"
#include "hairsim/sim/state.h"
#include "hairsim/sim/step.h"

namespace hairsim {

enum class Figure5Variant { kDry, kWet, kFixative };
const char* Figure5VariantName(Figure5Variant v);

// The paper's figure 5: the figure5 groom in gusty wind from the front-left,
// dry, fully wet, or with fixative applied everywhere (bonds formed).
WindDef Figure5Wind();
Status MakeFigure5Scene(Figure5Variant variant, uint64_t seed, StepWorkspace* workspace,
                        HairModel* model, HairState* state);

}  // namespace hairsim
