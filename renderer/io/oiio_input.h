// oiio_input.h — reading images with OpenImageIO: opening by the reader the extension names, pixels band by band.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

namespace diffenv {

// Opens `path` with the reader its extension names, without OIIO's trial of every other format on a
// corrupt file; an unknown extension falls back to OIIO's probing. Values as stored (no premultiplying
// of PNG alpha). Only the header is read. nullptr with `error` set on failure.
std::unique_ptr<OIIO::ImageInput> openImageInput(const std::string& path, std::string& error);

// Reads channels [0, channels) of the whole image into RGBA-strided floats (the rest of each texel
// untouched), band by band: the buffer grows only as data arrives, so a corrupt file that claims a big
// image fails before its memory is touched. "" on success, else "corrupt or truncated pixel data: ...".
std::string readImageBands(OIIO::ImageInput& in, int channels, std::vector<float>& rgba);

}  // namespace diffenv
