#pragma once
// Animated, endlessly looping GIF files of RgbImages, through giflib. Frames are mapped to a
// fixed 6x7x6 RGB palette (252 colours), without dithering: deterministic, the same palette for
// every frame, and cheap enough to run per frame of a rollout video.
//
// The file appears atomically: frames go to PATH.partial, finish() renames it to PATH; a writer
// destroyed without finish() (an exception, an aborted run) removes the partial file.
#include <memory>
#include <string>

#include "seil/core/atomic_file.h"
#include "seil/core/rgb_image.h"

// giflib's handle; declared here so that the header does not pull in gif_lib.h.
struct GifFileType;

namespace seil::imageio {

class GifWriter {
 public:
  // delay_centiseconds: time each frame is shown, 1/100 s (GIF's unit). Throws seil::Error if
  // the size or delay is out of range or PATH.partial cannot be created.
  GifWriter(const std::string& path, int width, int height, int delay_centiseconds = 20);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // Appends one frame; it must be width x height. Throws seil::Error otherwise or after finish().
  void add(const RgbImage& frame);

  // Closes the file and renames it to path. Throws seil::Error if no frame was added or the
  // file cannot be completed; the partial file is then removed by the destructor.
  void finish();

  int frame_count() const { return frames_; }
  const std::string& path() const { return path_; }

 private:
  void abandon() noexcept;  // closes (if open) and removes the partial file
  // The reason for giflib's failure `code`: the file's own (errno's words) when a write failed.
  std::string failure(const char* what, int code) const;

  std::string path_;
  std::unique_ptr<AtomicFile> file_;
  int width_;
  int height_;
  int delay_centiseconds_;
  int frames_ = 0;
  bool finished_ = false;
  GifFileType* gif_ = nullptr;
};

}  // namespace seil::imageio
