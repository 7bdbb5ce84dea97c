// screenshot.cpp — unique screenshot names and the readback + writeImage of the target.
#include "app/viewer/screenshot.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "renderer/io/image_io.h"

namespace diffenv {

namespace fs = std::filesystem;

Result<std::string> reserveScreenshotPath(const std::string& dir, const std::string& ext, std::time_t now) {
  std::tm tm{};
  localtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &tm);
  for (int n = 1; n < 100000; ++n) {
    fs::path p = fs::path(dir) / ("diffenv-" + std::string(stamp) + "-" + std::to_string(n) + "." + ext);
    int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      return Result<std::string>::ok(p.string());
    }
    if (errno != EEXIST) return Result<std::string>::fail(p.string() + ": " + std::strerror(errno));
  }
  return Result<std::string>::fail(dir + ": no free screenshot name");
}

Result<std::string> writeScreenshot(Renderer& r, const std::string& path, const std::string& ext,
                                    const DisplaySettings& display) {
  std::string dest = path;
  bool reserved = false;
  if (dest.empty()) {
    Result<std::string> name = reserveScreenshotPath(".", ext, std::time(nullptr));
    if (!name) return name;
    dest = fs::path(*name).lexically_normal().string();
    reserved = true;
  }
  ImageRGBA img = readbackTarget(r);
  WriteOptions wo;
  wo.display = display;
  wo.exrPixel = ExrPixel::Half;
  Result<bool> w = writeImage(dest, img, wo);  // replaces the empty placeholder atomically
  if (!w) {
    std::error_code ec;
    if (reserved) fs::remove(dest, ec);
    return Result<std::string>::fail(w.error());
  }
  std::error_code ec;
  fs::path abs = fs::absolute(dest, ec);
  return Result<std::string>::ok(ec ? dest : abs.lexically_normal().string());
}

}  // namespace diffenv
