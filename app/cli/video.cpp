// video.cpp — the ffmpeg pipe for image sequences, frame patterns and output folders.
#include "app/cli/video.h"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "renderer/core/result.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

// The placeholder at `open` ('{'): its length and zero-pad width, or length 0 if it is not one.
struct Placeholder {
  size_t length = 0;
  int width = 0;
  bool zeroPad = false;
};
Placeholder placeholderAt(const std::string& s, size_t open) {
  Placeholder p;
  size_t close = s.find('}', open);
  if (close == std::string::npos) return p;
  const std::string spec = s.substr(open + 1, close - open - 1);
  if (!spec.empty()) {
    if (spec[0] != ':' || spec.back() != 'd') return p;
    std::string digits = spec.substr(1, spec.size() - 2);
    if (!digits.empty() && digits[0] == '0') {
      p.zeroPad = true;
      digits = digits.substr(1);
    }
    if (digits.size() > 2 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return p;
    p.width = digits.empty() ? 0 : std::stoi(digits);
    if (p.width > 12) return p;
  }
  p.length = close - open + 1;
  return p;
}

}  // namespace

std::string findOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::string list(path);
  for (size_t start = 0; start <= list.size();) {
    size_t end = std::min(list.find(':', start), list.size());
    std::string dir = end > start ? list.substr(start, end - start) : ".";
    fs::path candidate = fs::path(dir) / program;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return {};
}

static std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// --video: ffmpeg on PATH and a folder the file can go in.
std::string checkVideoOutput(const std::string& video) {
  std::string ffmpeg = findOnPath("ffmpeg");
  if (ffmpeg.empty())
    throw InputError{
        "--video: ffmpeg is not on PATH (install it, e.g. apt-get install ffmpeg, or write PNG frames with -o DIR)"};
  fs::path parent = fs::path(video).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError{"--video: " + video + ": folder " + parent.string() + " does not exist"};
  if (fs::is_directory(video, ec)) throw InputError{"--video: " + video + " is a folder"};
  return ffmpeg;
}

VideoPipe openVideo(const std::string& ffmpeg, const std::string& file, uint32_t w, uint32_t h, double fps) {
  VideoPipe v;
  v.dest = file;
  fs::path d(file);
  v.temp = (d.parent_path() / ("." + d.stem().string() + ".tmp" + std::to_string(::getpid()) + d.extension().string()))
               .string();
  char rate[32];
  std::snprintf(rate, sizeof(rate), "%.6g", fps);
  std::string cmd = shellQuote(ffmpeg) + " -hide_banner -loglevel error -nostdin -y -f rawvideo -pix_fmt rgb24 -s " +
                    std::to_string(w) + "x" + std::to_string(h) + " -r " + rate +
                    " -i - -vf 'scale=trunc(iw/2)*2:trunc(ih/2)*2' -pix_fmt yuv420p " + shellQuote(v.temp);
  v.oldSigpipe = std::signal(SIGPIPE, SIG_IGN);  // a dying ffmpeg is an error message, not a killed diffenv
  v.pipe = ::popen(cmd.c_str(), "w");
  if (!v.pipe) {
    std::signal(SIGPIPE, v.oldSigpipe);
    throw std::runtime_error("cannot start ffmpeg");
  }
  return v;
}

void closeVideo(VideoPipe& v, bool ok) {
  if (!v.pipe) return;
  int status = ::pclose(v.pipe);
  v.pipe = nullptr;
  std::signal(SIGPIPE, v.oldSigpipe);
  std::error_code ec;
  if (!ok) {
    fs::remove(v.temp, ec);
    return;
  }
  if (status != 0) {
    fs::remove(v.temp, ec);
    throw std::runtime_error("ffmpeg failed writing " + v.dest + " (exit status " + std::to_string(status) + ")");
  }
  fs::rename(v.temp, v.dest, ec);
  if (ec) throw std::runtime_error(v.dest + ": cannot move the video into place (" + ec.message() + ")");
}

void writeVideoFrame(VideoPipe& v, const ImageRGBA& img, const DisplaySettings& display) {
  std::vector<unsigned char> rgba = toDisplay8(img, display);
  std::vector<unsigned char> rgb(size_t(img.width) * img.height * 3);
  for (size_t i = 0, n = size_t(img.width) * img.height; i < n; ++i)
    for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = rgba[i * 4 + c];
  if (std::fwrite(rgb.data(), 1, rgb.size(), v.pipe) != rgb.size())
    throw std::runtime_error("ffmpeg stopped reading frames (see its message above)");
}

void checkFramePattern(const std::string& flag, const std::string& pattern) {
  int found = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '}')
      throw InputError{flag + ": '" + pattern + "': a '}' without its '{' (the frame number is {} or {:04d})"};
    if (pattern[i] != '{') continue;
    const Placeholder p = placeholderAt(pattern, i);
    if (!p.length)
      throw InputError{flag + ": '" + pattern + "': only {} or {:0Nd} may stand for the frame number (e.g. {:04d})"};
    ++found;
    i += p.length - 1;
  }
  if (found == 0)
    throw InputError{flag + ": '" + pattern +
                     "' has no {} placeholder for the frame number (e.g. 'frames/frame_{:04d}.png')"};
  if (found > 1)
    throw InputError{flag + ": '" + pattern + "' has " + std::to_string(found) +
                     " placeholders; the frame number goes in exactly one"};
  if (pattern.find('/', pattern.find('{')) != std::string::npos)
    throw InputError{flag + ": '" + pattern + "': the frame number goes in the file name, not the folder"};
}

std::string expandFramePattern(const std::string& pattern, uint32_t frame) {
  const size_t open = pattern.find('{');
  if (open == std::string::npos) return pattern;
  const Placeholder p = placeholderAt(pattern, open);
  if (!p.length) return pattern;
  char num[32];
  std::snprintf(num, sizeof num, p.zeroPad ? "%0*u" : "%*u", p.width, frame);
  return pattern.substr(0, open) + num + pattern.substr(open + p.length);
}

void ensureWritableFolder(const std::string& flag, const std::string& dir) {
  const fs::path p = dir.empty() ? fs::path(".") : fs::path(dir);
  std::error_code ec;
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw InputError{flag + ": " + p.string() + " exists and is not a folder"};
  } else if (!fs::create_directories(p, ec) && ec) {
    throw InputError{flag + ": " + p.string() + ": cannot create the folder (" + ec.message() + ")"};
  }
  if (::access(p.c_str(), W_OK | X_OK) != 0) throw InputError{flag + ": " + p.string() + ": folder is not writable"};
}

}  // namespace diffenv
