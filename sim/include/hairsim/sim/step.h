// One simulation step as a list of named, timed stages:
// substances -> forces -> solve -> local skeleton -> hair collisions ->
// body collisions -> bonds.
#pragma once

#include <array>
#include <cstddef>
#include <memory>

#include "hairsim/sim/status.h"

namespace hairsim {

struct HairModel;
struct HairState;
class ThreadPool;

enum class Stage {
  kSubstances,
  kForces,
  kSolve,
  kLocalSkeleton,
  kHairCollision,
  kBodyCollision,
  kBonds,
  kCount
};
inline constexpr int kStageCount = static_cast<int>(Stage::kCount);
const char* StageName(Stage stage);

struct StepProfile {
  std::array<double, kStageCount> stage_ms{};  // wall time of each stage, ms
  double total_ms = 0.0;
  // Pairwise interaction: touching section pairs resolved; volumetric: grid
  // cells over their target density (MaterialDef::hair_interaction).
  int hair_contacts = 0;
  int body_contacts = 0;
  int bonds_broken = 0;
  int bonds = 0;
  // Adds another step's figures (times and counts).
  void Accumulate(const StepProfile& other);
};

// The most touching section pairs a pass holds by default: ~110 bytes each
// at the peak (the blocks' lists, the joined list and the response's
// slots), ~440 MB. Figure 5 has ~80k, every-strand ~2.1M; a groom of
// thousands of thick, long wisps can have hundreds of millions, which
// would exhaust memory.
inline constexpr size_t kMaxSectionPairs = 4'000'000;

struct StepOptions {
  double dt = 1.0 / 30.0;  // s
  bool hair_collisions = true;
  bool body_collisions = true;
  // A step whose hair touches in more section pairs fails (kResourceExhausted)
  // and leaves the state as it was, rather than exhaust memory.
  size_t max_hair_pairs = kMaxSectionPairs;
};

// Threads and scratch memory for stepping one session. Owned by the caller;
// holds nothing that affects results. ApplyFixative borrows it too.
class StepWorkspace {
 public:
  explicit StepWorkspace(int threads);
  ~StepWorkspace();
  StepWorkspace(const StepWorkspace&) = delete;
  StepWorkspace& operator=(const StepWorkspace&) = delete;
  ThreadPool* pool() { return pool_.get(); }

  // The stages' scratch, kept between steps; defined inside the core
  // (sim/src/workspace.h).
  struct Scratch;
  Scratch* scratch() { return scratch_.get(); }

  // Bytes the scratch holds now: it grows with the hair's touching pairs
  // (~110 bytes each) and is kept from step to step.
  size_t ScratchBytes() const;
  // Gives the scratch back to the system; the next step allocates afresh.
  // Changes no result.
  void Trim();

 private:
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<Scratch> scratch_;
};

Status ValidateStepOptions(const StepOptions& options);

// Advances `state` by options.dt. The model is only read.
Status Step(const HairModel& model, const StepOptions& options, StepWorkspace* workspace,
            HairState* state, StepProfile* profile);

}  // namespace hairsim
