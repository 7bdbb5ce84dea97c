// video.h — image sequences out: the ffmpeg pipe (the demo's and the turntable's) and numbered frame patterns.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>

#include "renderer/core/settings.h"
#include "renderer/io/image_io.h"

namespace diffenv {

// The full path of `program` on $PATH, or "" when it is not there.
std::string findOnPath(const std::string& program);

// --video: ffmpeg on PATH and a folder the file can go in; returns ffmpeg's path. InputError otherwise.
std::string checkVideoOutput(const std::string& video);

// ffmpeg reading raw RGB frames on stdin, writing a temporary file beside the video, renamed at the end.
struct VideoPipe {
  FILE* pipe = nullptr;
  std::string temp, dest;
  void (*oldSigpipe)(int) = nullptr;
};
VideoPipe openVideo(const std::string& ffmpeg, const std::string& file, uint32_t w, uint32_t h, double fps);
// ok = false (an early exit): the temporary file is removed. ok = true: moved into place, or throws.
void closeVideo(VideoPipe& v, bool ok);
// One frame, tone-mapped for display (toDisplay8) and sent as RGB.
void writeVideoFrame(VideoPipe& v, const ImageRGBA& img, const DisplaySettings& display);

// A frame pattern: a path with exactly one placeholder {} or {:Nd} / {:0Nd} (N <= 12) for the frame number,
// e.g. frames/frame_{:04d}.png. Throws InputError "FLAG: 'PATTERN' ..." (one line) when it has none, two,
// or another brace.
void checkFramePattern(const std::string& flag, const std::string& pattern);
std::string expandFramePattern(const std::string& pattern, uint32_t frame);

// Creates `dir` (with its parents) when it does not exist; InputError when it cannot, or when it is not a
// writable folder. "" is the current folder.
void ensureWritableFolder(const std::string& flag, const std::string& dir);

}  // namespace diffenv
