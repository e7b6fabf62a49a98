// An off-screen OpenGL 3.3 core context through OSMesa (llvmpipe): no display, no GPU.
// Only commands that render create one; `autorvo run` without --frames/--video never does.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace arvo::cli {

class OsmesaContext {
 public:
  /// Creates a core-profile 3.3 context (llvmpipe gives 4.5) with an RGBA w x h buffer and
  /// makes it current on the calling thread. Returns nullptr and sets *error with the reason
  /// on failure. The environment variable AUTORVO_NO_GL=1 makes creation fail on purpose
  /// (tests use it to prove that a command never creates a context).
  static std::unique_ptr<OsmesaContext> create(int width, int height, std::string* error);
  ~OsmesaContext();
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  /// Binds the context and its buffer to the calling thread.
  bool makeCurrent();
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  OsmesaContext() = default;
  void* ctx_ = nullptr;  ///< OSMesaContext
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> buffer_;  ///< RGBA8, bottom row first
};

}  // namespace arvo::cli
