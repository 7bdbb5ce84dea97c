// hdr_header.h — our own check of Radiance and OpenEXR headers, before OIIO (which trusts them) opens a file.
//
// OIIO 2.4 and OpenEXR allocate what a header claims: a Radiance resolution line of 8888888x4 aborts the
// process in read_image(), and an EXR attribute whose size field says 1.5 GB is allocated inside open().
// This reads only the header bytes, never more than the file holds, and refuses such claims first.
#pragma once
#include <string>

namespace diffenv {

struct HeaderLimits {
  long long maxDimension = 16384;    // per side
  long long maxPixels = 64ll << 20;  // width * height
};

struct HeaderInfo {
  enum class Format { Other, Radiance, OpenExr };
  Format format = Format::Other;  // by the file's magic bytes, not its name
  long long width = 0;            // as claimed (the first part's data window for EXR)
  long long height = 0;
};

// Examines `path` if it starts with a Radiance ("#?") or OpenEXR magic; other files are left to OIIO.
// Returns "" when the file may be opened, else the cause on one line without the path, e.g.
// "header claims 8888888x4 pixels, more than the 16384-pixel limit per side".
std::string precheckHeader(const std::string& path, const HeaderLimits& limits, HeaderInfo* info = nullptr);

}  // namespace diffenv
