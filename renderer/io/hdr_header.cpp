// hdr_header.cpp — reading Radiance and OpenEXR headers ourselves, refusing claims beyond the limits or the file.
#include "renderer/io/hdr_header.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <vector>

namespace diffenv {
namespace {

constexpr size_t kMaxRadianceHeader = 64 * 1024;
constexpr long long kHuge = 1000000000000000000ll;  // claimed numbers are clamped to 1e18
constexpr int kMaxAttributes = 100000;
constexpr size_t kMaxParts = 10000;

// "header claims WxH pixels" and why that is too much; "" when within the limits.
std::string claimError(long long w, long long h, const HeaderLimits& limits) {
  const std::string claim = "header claims " + std::to_string(w) + "x" + std::to_string(h) + " pixels";
  if (w <= 0 || h <= 0) return claim + ", an empty image";
  if (w > limits.maxDimension || h > limits.maxDimension)
    return claim + ", more than the " + std::to_string(limits.maxDimension) + "-pixel limit per side";
  if (w > kHuge / h || w * h > limits.maxPixels)
    return claim + ", more than the " + std::to_string(limits.maxPixels) + "-pixel limit";
  return {};
}

// Quotes text from a file for a message: printable ASCII only, at most 40 characters.
std::string printable(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  return out + (s.size() > 40 ? "..." : "");
}

// ---- Radiance ---------------------------------------------------------------------------------------------

// One "[+-][XY] <digits>" of a resolution line, from s[i]; advances i.
bool parseAxis(const std::string& s, size_t& i, char& axis, long long& n) {
  while (i < s.size() && s[i] == ' ') ++i;
  if (i + 1 >= s.size() || (s[i] != '+' && s[i] != '-') || (s[i + 1] != 'X' && s[i + 1] != 'Y')) return false;
  axis = s[i + 1];
  i += 2;
  while (i < s.size() && s[i] == ' ') ++i;  // like OIIO's sscanf, "-Y4" is accepted too
  const size_t digits = i;
  n = 0;
  for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i) n = n < kHuge / 10 ? n * 10 + (s[i] - '0') : kHuge;
  return i > digits;
}

// Fewest bytes OIIO's reader accepts for one scanline of `length` pixels: new-style RLE needs a 4-byte
// marker and, per component, a 2-byte run for every 127 pixels; outside 8..32767 pixels it is flat RGBE.
long long minScanlineBytes(long long length) {
  if (length >= 8 && length <= 32767) return 4 + 8 * ((length + 126) / 127);
  return 4 * length;
}

std::string checkRadiance(const std::string& head, std::uintmax_t fileBytes, const HeaderLimits& limits,
                          HeaderInfo& info) {
  const size_t blank = head.find("\n\n");
  const size_t lineEnd = blank == std::string::npos ? blank : head.find('\n', blank + 2);
  if (lineEnd == std::string::npos)
    return fileBytes > head.size() ? "Radiance header longer than 64 KB" : "Radiance header has no resolution line";
  const std::string line = head.substr(blank + 2, lineEnd - blank - 2);
  size_t i = 0;
  char a1 = 0, a2 = 0;
  long long n1 = 0, n2 = 0;
  const bool parsed = parseAxis(line, i, a1, n1) && parseAxis(line, i, a2, n2) && a1 != a2 &&
                      line.find_first_not_of(' ', i) == std::string::npos;
  if (!parsed) return "malformed Radiance resolution line \"" + printable(line) + "\"";
  // "-Y H +X W": H scanlines of W pixels; "+X W -Y H": W scanlines (columns) of H pixels.
  info.height = a1 == 'Y' ? n1 : n2;
  info.width = a1 == 'Y' ? n2 : n1;
  if (std::string err = claimError(info.width, info.height, limits); !err.empty()) return err;
  const long long need = n1 * minScanlineBytes(n2), have = static_cast<long long>(fileBytes - (lineEnd + 1));
  if (have < need)
    return "header claims " + std::to_string(info.width) + "x" + std::to_string(info.height) + " pixels, but the " +
           std::to_string(fileBytes) + "-byte file cannot hold them";
  return {};
}

// ---- OpenEXR ------------------------------------------------------------------------------------------------

// Reads a file front to back, never past its end.
class ByteReader {
 public:
  ByteReader(const std::string& path, std::uintmax_t size) : in_(path, std::ios::binary), size_(size) {}
  std::uintmax_t remaining() const { return size_ - pos_; }
  bool read(void* dst, size_t n) {
    if (n > remaining() || !in_.read(static_cast<char*>(dst), std::streamsize(n))) return false;
    pos_ += n;
    return true;
  }
  bool skip(std::uintmax_t n) {
    if (n > remaining() || !in_.seekg(std::streamoff(n), std::ios::cur)) return false;
    pos_ += n;
    return true;
  }
  bool readU32(std::uint32_t& v) {
    unsigned char b[4];
    if (!read(b, 4)) return false;
    v = b[0] | (std::uint32_t(b[1]) << 8) | (std::uint32_t(b[2]) << 16) | (std::uint32_t(b[3]) << 24);
    return true;
  }
  bool readI32(std::int32_t& v) {
    std::uint32_t u;
    if (!readU32(u)) return false;
    v = static_cast<std::int32_t>(u);
    return true;
  }
  // A NUL-terminated string of at most maxLen characters.
  bool readName(std::string& s, size_t maxLen) {
    s.clear();
    for (char c; read(&c, 1);) {
      if (c == '\0') return true;
      if (s.size() == maxLen) return false;
      s += c;
    }
    return false;
  }

 private:
  std::ifstream in_;
  std::uintmax_t size_;
  std::uintmax_t pos_ = 0;
};

struct ExrPart {
  bool hasWindow = false;
  long long width = 0, height = 0;
  bool hasTiles = false;
  long long tileWidth = 0, tileHeight = 0;
  int compression = -1;
  std::string type;  // multi-part files: "scanlineimage", "tiledimage", "deepscanline", "deeptile"
};

// The attributes this check needs; every other value is skipped without being read.
bool readKnownAttribute(ByteReader& r, const std::string& name, const std::string& type, std::int32_t size,
                        ExrPart& part) {
  if (name == "dataWindow" && type == "box2i" && size == 16) {
    std::int32_t b[4];
    for (std::int32_t& v : b)
      if (!r.readI32(v)) return false;
    part.hasWindow = true;
    part.width = static_cast<long long>(b[2]) - b[0] + 1;
    part.height = static_cast<long long>(b[3]) - b[1] + 1;
    return true;
  }
  if (name == "tiles" && type == "tiledesc" && size == 9) {
    std::uint32_t w, h;
    unsigned char mode;
    if (!r.readU32(w) || !r.readU32(h) || !r.read(&mode, 1)) return false;
    part.hasTiles = true;
    part.tileWidth = w;
    part.tileHeight = h;
    return true;
  }
  if (name == "compression" && type == "compression" && size == 1) {
    unsigned char c;
    if (!r.read(&c, 1)) return false;
    part.compression = c;
    return true;
  }
  if (name == "type" && type == "string" && size <= 64) {
    part.type.resize(size_t(size));
    return r.read(part.type.data(), part.type.size());
  }
  return r.skip(std::uintmax_t(size));
}

// One header: attributes up to the terminating NUL. `empty` tells a lone NUL (end of a multi-part list).
std::string readExrHeader(ByteReader& r, size_t maxName, ExrPart& part, bool& empty) {
  for (int count = 0; count < kMaxAttributes; ++count) {
    std::string name, type;
    if (!r.readName(name, maxName)) return "malformed or truncated OpenEXR header";
    if (name.empty()) {
      empty = count == 0;
      return {};
    }
    std::int32_t size = 0;
    if (!r.readName(type, maxName) || !r.readI32(size)) return "malformed or truncated OpenEXR header";
    if (size < 0 || std::uintmax_t(size) > r.remaining())
      return "OpenEXR attribute \"" + printable(name) + "\" claims " + std::to_string(size) +
             " bytes, more than the file holds";
    if (!readKnownAttribute(r, name, type, size, part)) return "malformed or truncated OpenEXR header";
  }
  return "OpenEXR header has more than " + std::to_string(kMaxAttributes) + " attributes";
}

// Scanlines per chunk of each OpenEXR compression; unknown ones get the largest (the lenient bound).
long long linesPerChunk(int compression) {
  static const int lines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
  return compression >= 0 && compression < 10 ? lines[compression] : 256;
}

// OIIO allocates whole tiles: a 16M-pixel-wide tile on a tiny image costs gigabytes.
std::string checkExrTiles(const ExrPart& p, const HeaderLimits& limits) {
  const long long tw = p.tileWidth, th = p.tileHeight;
  const bool plausible = tw > 0 && th > 0 && (tw <= p.width || tw <= 4096) && (th <= p.height || th <= 4096) &&
                         tw * th <= limits.maxPixels;
  if (plausible) return {};
  return "OpenEXR tiles of " + std::to_string(tw) + "x" + std::to_string(th) + " pixels are implausible for a " +
         std::to_string(p.width) + "x" + std::to_string(p.height) + " image";
}

// The part's size, tiles and chunk count; adds the bytes its offset table takes to `offsetBytes`.
std::string checkExrPart(const ExrPart& p, bool tiledFlag, const HeaderLimits& limits, long long& offsetBytes) {
  if (p.type.rfind("deep", 0) == 0) return "deep OpenEXR images are not supported";
  if (!p.hasWindow) return "OpenEXR header has no dataWindow";
  if (std::string err = claimError(p.width, p.height, limits); !err.empty()) return err;
  long long chunks = 0;
  if (p.hasTiles || tiledFlag) {
    if (!p.hasTiles) return "tiled OpenEXR header has no tile description";
    if (std::string err = checkExrTiles(p, limits); !err.empty()) return err;
    chunks = ((p.width + p.tileWidth - 1) / p.tileWidth) * ((p.height + p.tileHeight - 1) / p.tileHeight);
  } else {
    chunks = (p.height + linesPerChunk(p.compression) - 1) / linesPerChunk(p.compression);
  }
  offsetBytes += 8 * chunks;
  return {};
}

std::string checkOpenExr(const std::string& path, std::uintmax_t fileBytes, const HeaderLimits& limits,
                         HeaderInfo& info) {
  ByteReader r(path, fileBytes);
  std::uint32_t magic = 0, version = 0;
  if (!r.readU32(magic) || !r.readU32(version)) return "truncated OpenEXR header";
  if ((version & 0xff) != 2) return "unsupported OpenEXR version " + std::to_string(version & 0xff);
  if (version & 0x800) return "deep OpenEXR images are not supported";
  const bool multiPart = version & 0x1000, tiledFlag = (version & 0x200) && !multiPart;
  const size_t maxName = (version & 0x400) ? 255 : 31;
  std::vector<ExrPart> parts;
  while (parts.size() < kMaxParts) {
    ExrPart part;
    bool empty = false;
    if (std::string err = readExrHeader(r, maxName, part, empty); !err.empty()) return err;
    if (empty && multiPart) break;
    parts.push_back(part);
    if (!multiPart) break;
  }
  if (parts.empty()) return "OpenEXR file has no parts";
  long long offsetBytes = 0;
  for (const ExrPart& p : parts)
    if (std::string err = checkExrPart(p, tiledFlag, limits, offsetBytes); !err.empty()) return err;
  info.width = parts[0].width;
  info.height = parts[0].height;
  if (std::uintmax_t(offsetBytes) > r.remaining())
    return "OpenEXR chunk table needs " + std::to_string(offsetBytes) + " bytes, the file has " +
           std::to_string(r.remaining()) + " left";
  return {};
}

std::string readHead(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string head(n, '\0');
  in.read(head.data(), std::streamsize(n));
  head.resize(size_t(std::max<std::streamsize>(in.gcount(), 0)));
  return head;
}

}  // namespace

std::string precheckHeader(const std::string& path, const HeaderLimits& limits, HeaderInfo* infoOut) {
  HeaderInfo info;
  std::error_code ec;
  const std::uintmax_t fileBytes = std::filesystem::file_size(path, ec);
  if (ec) return "cannot read the file size: " + ec.message();
  const std::string head = readHead(path, size_t(std::min<std::uintmax_t>(fileBytes, kMaxRadianceHeader)));
  std::string err;
  if (head.size() >= 2 && head[0] == '#' && head[1] == '?') {
    info.format = HeaderInfo::Format::Radiance;
    err = checkRadiance(head, fileBytes, limits, info);
  } else if (head.size() >= 4 && head.compare(0, 4, "\x76\x2f\x31\x01") == 0) {
    info.format = HeaderInfo::Format::OpenExr;
    err = checkOpenExr(path, fileBytes, limits, info);
  }
  if (infoOut) *infoOut = info;
  return err;
}

}  // namespace diffenv
