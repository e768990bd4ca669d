// The buffers each session's renders reuse from frame to frame, kept beside
// the sessions table so that a session stays about the simulation.
//
// A frame's strands and image are large (a figure-5 frame's strands are
// ~26 MB), and writing fresh pages costs about as much as drawing, so each
// session that has rendered keeps its own: ~27 MB for figure 5 (64 such
// sessions: ~1.7 GB of the pod's 6 GiB). A session's buffers go when it
// leaves the table (deleted or reaped), once no render uses them.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "hairsim/renderer/scene.h"
#include "hairsim/sim/geometry.h"
#include "session_manager.h"

namespace hairsim {

class RenderCache final : public SessionListener {
 public:
  struct Buffers {
    std::mutex mu;  // held from building the strands until the frame is encoded
    StrandGeometry strands;
    std::vector<int> wisp_stride;  // the strands built per wisp (WispStrides)
    Image image;
    MemoryBudget::Reservation memory;  // what keeping them holds of the budget
  };

  // Listens to `sessions` (which must outlive the cache) for sessions that leave.
  explicit RenderCache(SessionManager* sessions);
  ~RenderCache() override;
  RenderCache(const RenderCache&) = delete;
  RenderCache& operator=(const RenderCache&) = delete;

  // Session `e`'s buffers, made on its first render. A session no longer in
  // the table gets buffers that are not kept: they go with the caller's.
  std::shared_ptr<Buffers> Get(const SessionEntry& e);
  // After a frame (with buffers->mu held): keeps the buffers for the next
  // frame if the memory budget holds them, else gives their memory back.
  void Keep(Buffers* buffers);
  int size();  // sessions holding buffers

  void SessionRemoved(const std::string& id) override;

 private:
  SessionManager* sessions_;
  std::mutex mu_;  // taken before the table's lock (Get asks the table)
  std::map<std::string, std::shared_ptr<Buffers>> buffers_;  // by session id
};

}  // namespace hairsim
