// oiio_input.cpp — opening an image with OpenImageIO by the reader its extension names.
#include "renderer/io/oiio_input.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace diffenv {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

std::unique_ptr<OIIO::ImageInput> openImageInput(const std::string& path, std::string& error) {
  std::string ext = lowerExtension(path);
  std::unique_ptr<OIIO::ImageInput> in;
  if (ext.size() > 1) in = OIIO::ImageInput::create(ext.substr(1), false);
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  if (!in) {
    OIIO::geterror();  // drop "no reader for this extension"
    in = OIIO::ImageInput::open(path, &config);
    if (!in) error = OIIO::geterror();
    if (error.find("could not find a format reader") != std::string::npos) error = "unknown image format";
    return in;
  }
  OIIO::ImageSpec spec;
  if (!in->open(path, spec, config)) {
    error = in->geterror();
    return nullptr;
  }
  return in;
}

}  // namespace diffenv
