#!/usr/bin/env python3
# xshot.py — screenshots of real X11 windows (XGetImage through ctypes, stdlib only) and pixel checks.
#
#   xshot.py capture WINDOW_ID OUT.png        the window's pixels as they are on the X server
#   xshot.py stats IMG.png [X Y W H]          mean and max luminance (0..255) of a region
#   xshot.py diff A.png B.png [X Y W H]       mean and max absolute difference (0..255) of two same-size images
#   xshot.py count IMG.png R G B TOL [X Y W H] pixels within TOL of colour (R, G, B)
#   xshot.py pixel IMG.png X Y                the pixel's R G B
import ctypes
import ctypes.util
import struct
import sys
import zlib


class XImage(ctypes.Structure):
    _fields_ = [("width", ctypes.c_int), ("height", ctypes.c_int), ("xoffset", ctypes.c_int),
                ("format", ctypes.c_int), ("data", ctypes.POINTER(ctypes.c_ubyte)),
                ("byte_order", ctypes.c_int), ("bitmap_unit", ctypes.c_int), ("bitmap_bit_order", ctypes.c_int),
                ("bitmap_pad", ctypes.c_int), ("depth", ctypes.c_int), ("bytes_per_line", ctypes.c_int),
                ("bits_per_pixel", ctypes.c_int), ("red_mask", ctypes.c_ulong), ("green_mask", ctypes.c_ulong),
                ("blue_mask", ctypes.c_ulong)]


def capture(window_id):
    x11 = ctypes.cdll.LoadLibrary(ctypes.util.find_library("X11") or "libX11.so.6")
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XGetImage.restype = ctypes.POINTER(XImage)
    x11.XGetImage.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_int, ctypes.c_uint,
                              ctypes.c_uint, ctypes.c_ulong, ctypes.c_int]
    x11.XGetGeometry.argtypes = [ctypes.c_void_p, ctypes.c_ulong] + [ctypes.c_void_p] * 7
    x11.XSync.argtypes = [ctypes.c_void_p, ctypes.c_int]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handler_type = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)
    x11.XSetErrorHandler.argtypes = [handler_type]
    x11.XSetErrorHandler.restype = ctypes.c_void_p
    errors = []
    handler = handler_type(lambda d, e: errors.append(1) or 0)  # keep Xlib from exiting on BadMatch
    x11.XSetErrorHandler(handler)
    d = x11.XOpenDisplay(None)
    if not d:
        sys.exit("xshot: cannot open the display")
    root, xx, yy = ctypes.c_ulong(), ctypes.c_int(), ctypes.c_int()
    w, h, border, depth = ctypes.c_uint(), ctypes.c_uint(), ctypes.c_uint(), ctypes.c_uint()
    if not x11.XGetGeometry(d, window_id, ctypes.byref(root), ctypes.byref(xx), ctypes.byref(yy), ctypes.byref(w),
                            ctypes.byref(h), ctypes.byref(border), ctypes.byref(depth)):
        sys.exit("xshot: no such window %#x" % window_id)
    img = x11.XGetImage(d, window_id, 0, 0, w.value, h.value, ctypes.c_ulong(0xFFFFFFFF).value, 2)  # ZPixmap
    x11.XSync(d, 0)
    if not img or errors:
        sys.exit("xshot: XGetImage failed (window not viewable?)")
    im = img.contents
    if im.bits_per_pixel != 32:
        sys.exit("xshot: %d bits per pixel not supported" % im.bits_per_pixel)
    raw = ctypes.string_at(im.data, im.bytes_per_line * im.height)
    shifts = [(m & -m).bit_length() - 1 for m in (im.red_mask, im.green_mask, im.blue_mask)]
    rgb = bytearray(im.width * im.height * 3)
    for y in range(im.height):
        row = struct.unpack_from("<%dI" % im.width, raw, y * im.bytes_per_line)
        o = y * im.width * 3
        for x, p in enumerate(row):
            rgb[o + 3 * x] = (p >> shifts[0]) & 255
            rgb[o + 3 * x + 1] = (p >> shifts[1]) & 255
            rgb[o + 3 * x + 2] = (p >> shifts[2]) & 255
    x11.XCloseDisplay(d)
    return im.width, im.height, bytes(rgb)


def write_png(path, w, h, rgb):
    rows = b"".join(b"\0" + rgb[y * w * 3:(y + 1) * w * 3] for y in range(h))
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(rows, 6)) + chunk(b"IEND", b""))


def read_png(path):
    """8-bit RGB or RGBA, non-interlaced PNGs (what write_png and OIIO write); returns w, h, RGB bytes."""
    data = open(path, "rb").read()
    pos, idat, w, h, ctype = 8, b"", 0, 0, 2
    while pos < len(data):
        n, tag = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if tag == b"IHDR":
            w, h, bits, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if bits != 8 or ctype not in (2, 6) or interlace:
                sys.exit("xshot: %s: only 8-bit RGB/RGBA non-interlaced PNGs" % path)
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw, stride = zlib.decompress(idat), w * bpp
    out, prev = bytearray(), bytearray(stride)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        prev = line
        for x in range(w):
            out += line[x * bpp:x * bpp + 3]
    return w, h, bytes(out)


def region(args, w, h):
    if len(args) >= 4:
        x, y, rw, rh = (int(v) for v in args[:4])
        return max(0, x), max(0, y), min(w, x + rw), min(h, y + rh)
    return 0, 0, w, h


def pixels(rgb, w, box):
    x0, y0, x1, y1 = box
    for y in range(y0, y1):
        for x in range(x0, x1):
            i = (y * w + x) * 3
            yield rgb[i], rgb[i + 1], rgb[i + 2]


def main(argv):
    cmd = argv[1] if len(argv) > 1 else ""
    if cmd == "capture":
        w, h, rgb = capture(int(argv[2], 0))
        write_png(argv[3], w, h, rgb)
        print("%dx%d" % (w, h))
    elif cmd == "stats":
        w, h, rgb = read_png(argv[2])
        lum = [0.2126 * r + 0.7152 * g + 0.0722 * b for r, g, b in pixels(rgb, w, region(argv[3:], w, h))]
        print("mean=%.2f max=%.2f" % (sum(lum) / max(1, len(lum)), max(lum) if lum else 0))
    elif cmd == "diff":
        wa, ha, a = read_png(argv[2])
        wb, hb, b = read_png(argv[3])
        if (wa, ha) != (wb, hb):
            sys.exit("xshot: sizes differ: %dx%d vs %dx%d" % (wa, ha, wb, hb))
        box = region(argv[4:], wa, ha)
        pa, pb = list(pixels(a, wa, box)), list(pixels(b, wb, box))
        diffs = [abs(x - y) for p, q in zip(pa, pb) for x, y in zip(p, q)]
        print("meandiff=%.3f maxdiff=%d" % (sum(diffs) / max(1, len(diffs)), max(diffs) if diffs else 0))
    elif cmd == "count":
        w, h, rgb = read_png(argv[2])
        want, tol = [int(v) for v in argv[3:6]], int(argv[6])
        n = sum(1 for p in pixels(rgb, w, region(argv[7:], w, h)) if all(abs(c - t) <= tol for c, t in zip(p, want)))
        print("count=%d" % n)
    elif cmd == "pixel":
        w, h, rgb = read_png(argv[2])
        x, y = int(argv[3]), int(argv[4])
        print("%d %d %d" % tuple(rgb[(y * w + x) * 3:(y * w + x) * 3 + 3]))
    else:
        sys.exit(__doc__ if __doc__ else "usage: xshot.py capture|stats|diff|count|pixel ...")


if __name__ == "__main__":
    main(sys.argv)
