// Real hair in: the strands of a hair file (hair_file.h) made into the
// wisps hairsim simulates. Strands are grouped by where they grow and how
// they run (balanced median splits of root and mid-length positions, then
// capacity-bounded k-means, so every wisp holds the same number of
// strands, give or take one); each wisp's skeleton is the mean of its
// strands at equal arc lengths along the longest, over the strands that
// reach each node (BuildModel splits it into a smooth global skeleton and
// the local one's curl); each
// strand is kept point by point, and BuildModel turns it into offsets from
// the local skeleton in its frames: the imported look rides on the
// simulated skeleton.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hairsim/sim/body.h"
#include "hairsim/sim/file_frame.h"
#include "hairsim/sim/groom.h"
#include "hairsim/sim/hair_file.h"
#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

// What an import did, for the caller to show: the frame it mapped the
// file by, what it guessed, what it left out and why, and the radius it
// gave a fibre.
struct ImportReport {
  FileFrame frame;
  bool scale_guessed = false, up_guessed = false;
  int strands_in_file = 0;        // what the reader found, kept or not
  int dropped_by_reader = 0;      // fewer than 2 points, or not finite
  int dropped_zero_length = 0;    // every point the same
  int dropped_outliers = 0;       // far from the rest (see WispsFromStrands)
  double fibre_radius = 0.0;      // m
  std::string fibre_radius_from;  // where it came from, a sentence
  bool head_fitted = false;       // the head from the roots (no mesh given)
};

// Wisps an import aims at when the caller sets no strands per wisp: the
// paper's figure-5 groom has 484.
inline constexpr int kImportWisps = 500;

struct ImportOptions {
  // Metres per file unit, [0, 1000]; 0: guessed (GuessHairFrame).
  double scale = 0.0;
  UpAxis up = UpAxis::kAuto;    // the file's up axis; kAuto: guessed
  int strands_per_wisp = 0;     // [1, 256]; 0: ceil(strands / kImportWisps), at most 256
  int nodes_per_skeleton = 16;  // [3, 64]
  // A head the caller placed in the head frame (a mesh: PlaceHeadMesh)
  // and the frame the hair's file shares with it; both or neither. The
  // hair is then mapped by `frame` and grows on `head` (not fitted).
  const FileFrame* frame = nullptr;
  const BodyDef* head = nullptr;
  // The most strand points (wisps x strands per wisp x nodes) the groom
  // may hold, checked on the file's strand count and again on the wisps
  // before either is allocated (ResourceExhausted); 0: no bound.
  int64_t max_points = 0;
};

// ResourceExhausted when `wisps` of `strands_per_wisp` strands of `nodes`
// points pass `max_points` strand points (0: no bound): the import's
// check, and the session table's.
Status CheckImportedPoints(int64_t wisps, int64_t strands_per_wisp, int64_t nodes,
                           int64_t max_points);

// The imported groom, in the head frame (+Y up), as BuildModel takes it.
struct ImportedGroom {
  int nwisp = 0, nstrand = 0, nnode = 0;
  // nwisp * nnode: each wisp's mean strand, m. BuildModel takes its
  // smoothed path as the global skeleton and the rest as the curl of the
  // local one (the dual skeleton of a generated groom).
  std::vector<Vec3> skeleton;
  std::vector<double> radius;  // per node: the cross-section that holds its strands, m
  // Per strand slot and node (nwisp * nstrand * nnode * 3): the strand's
  // point at rest, m. A strand shorter than its wisp ends early: its
  // points past its tip are NaN (drawn ending there), and a slot a short
  // wisp does not fill is NaN throughout (not drawn).
  std::vector<float> points;
  std::vector<Vec3> strand_color;  // per strand slot, linear RGB
  int strands = 0;                 // strands kept
  int dropped = 0;                 // strands the file held that were left out
  double scale = 1.0;              // metres per file unit used
  // The body the hair grows on: the default head scaled and moved to the
  // strands' roots where they lie on a head-like cap (a sphere in the
  // default head's proportions fits them within 10% of its radius), neck
  // and shoulders following it; else the default body. A session of this
  // groom uses it; a snapshot keeps it as the model's body.
  BodyDef body;
  bool head_fitted = false;
  ImportReport report;  // not kept by snapshots
};

// The strands as wisps (docs/MODEL.md, "Imported hair"): mapped into the
// head frame (options.frame, or a guessed scale and up axis and an offset
// that puts the head fitted to the roots where the default head is),
// strands of one point or none and outliers left out, grouped into wisps,
// each wisp's skeleton the mean of the strands that reach each of its
// nodes. InvalidArgument naming the problem for a set with no strand to
// simulate, or options out of range.
Status WispsFromStrands(const StrandSet& strands, const ImportOptions& options, ImportedGroom* out);

// The groom of imported hair: its counts, no interpolated children (the
// file's strands are the hair), and `seed`.
GroomDef ImportedGroomDef(std::shared_ptr<const ImportedGroom> imported, uint64_t seed);

}  // namespace hairsim
