// Real hair in: the strands of a hair file (hair_file.h) made into the
// wisps hairsim simulates. Strands are grouped by where they grow and how
// they run (balanced median splits of root and mid-length positions, then
// capacity-bounded k-means, so every wisp holds the same number of
// strands, give or take one); each wisp's skeleton is the mean of its
// strands resampled by arc length to the model's node count (BuildModel
// splits it into a smooth global skeleton and the local one's curl); each
// strand is kept point by point, and BuildModel turns it into offsets from
// the local skeleton in its frames: the imported look rides on the
// simulated skeleton.
#pragma once

#include <memory>
#include <vector>

#include "hairsim/sim/body.h"
#include "hairsim/sim/groom.h"
#include "hairsim/sim/hair_file.h"
#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

enum class UpAxis { kY, kZ };

// A file's point in the head frame: scaled to metres, and a +Z up file
// turned to +Y up (x, y, z) -> (x, z, -y), a right-handed turn about x.
inline Vec3 FileToHeadFrame(const Vec3& v, double scale, UpAxis up) {
  return scale * (up == UpAxis::kZ ? Vec3(v.x(), v.z(), -v.y()) : v);
}
// Metres per file unit guessed from the extent of what a file holds (hair
// tools write centimetres as often as metres): over 500 units millimetres,
// over 5 centimetres, else metres.
inline double GuessMetresPerUnit(double extent) {
  return extent > 500.0 ? 0.001 : extent > 5.0 ? 0.01 : 1.0;
}

struct ImportOptions {
  // Metres per file unit; 0: guessed from the hair's extent (hair tools
  // write centimetres as often as metres: extents over 5 units are taken as
  // centimetres, over 500 as millimetres).
  double scale = 0.0;
  UpAxis up = UpAxis::kY;       // the file's up axis; +Z up files are turned to +Y up
  int strands_per_wisp = 20;    // [1, 256]
  int nodes_per_skeleton = 16;  // [3, 64]
};

// The imported groom, in the head frame (+Y up), as BuildModel takes it.
struct ImportedGroom {
  int nwisp = 0, nstrand = 0, nnode = 0;
  // nwisp * nnode: each wisp's mean strand, m. BuildModel takes its
  // smoothed path as the global skeleton and the rest as the curl of the
  // local one (the dual skeleton of a generated groom).
  std::vector<Vec3> skeleton;
  std::vector<double> radius;  // per node: the cross-section that holds its strands, m
  // Per strand slot and node (nwisp * nstrand * nnode * 3): the strand's
  // point at rest, m; NaN for a slot a short wisp does not fill (not drawn).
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
};

// InvalidArgument naming the problem for a set that has no strand, options
// out of range, or hair that does not fit (after scaling, every point
// within 5 m of the origin).
Status WispsFromStrands(const StrandSet& strands, const ImportOptions& options, ImportedGroom* out);

// The groom of imported hair: its counts, no interpolated children (the
// file's strands are the hair), and `seed`.
GroomDef ImportedGroomDef(std::shared_ptr<const ImportedGroom> imported, uint64_t seed);

}  // namespace hairsim
