// oiio_input.h — opening an image with OpenImageIO by the reader its extension names (header only).
#pragma once
#include <memory>
#include <string>

#include <OpenImageIO/imageio.h>

namespace diffenv {

// ".exr" for "a/B.EXR": the extension, lower case, with its dot ("" when none).
std::string lowerExtension(const std::string& path);

// Opens `path` with the reader its extension names, without OIIO's trial of every other format on a
// corrupt file; an unknown extension falls back to OIIO's probing. Values as stored (no premultiplying
// of PNG alpha). Only the header is read. nullptr with `error` set on failure.
std::unique_ptr<OIIO::ImageInput> openImageInput(const std::string& path, std::string& error);

}  // namespace diffenv
