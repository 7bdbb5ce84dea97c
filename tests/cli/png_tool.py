#!/usr/bin/env python3
# png_tool.py — checks on diffenv's 8-bit PNGs with the standard library only (zlib, struct).
#
#   png_tool.py size IMG.png                 WxH
#   png_tool.py white IMG.png X Y W H [TOL]   pixels within TOL (default 8) of white (255, 255, 255) in the region
#   png_tool.py blur IMG.png                  fig 6: the spheres (alpha > 0 runs along the row of centres,
#                                             so render with --no-background) and, per sphere from left to
#                                             right, its high-frequency energy: the mean absolute Laplacian
#                                             of the luminance of 4x4-pixel block means inside 70 % of the
#                                             disc (blocks average the Monte Carlo noise away, detail stays)
#   png_tool.py blocks IMG.png N              the mean R, G, B (and A) of each NxN-pixel block, row by row, as a
#                                             JSON list of lists (a small image's fingerprint: tests/cli/compat_test.sh)
import json
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit("%s: not a PNG" % path)
    pos, idat, w, h, ch = 8, b"", 0, 0, 0
    while pos < len(data):
        n, typ = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if typ == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or interlace != 0 or ctype not in (2, 6):
                sys.exit("%s: only 8-bit RGB/RGBA, not interlaced" % path)
            ch = 3 if ctype == 2 else 4
        elif typ == b"IDAT":
            idat += body
        elif typ == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride, rows, prev, p = w * ch, [], bytearray(w * ch), 0
    for _ in range(h):
        f, line = raw[p], bytearray(raw[p + 1:p + 1 + stride])
        p += 1 + stride
        for i in range(stride):
            a = line[i - ch] if i >= ch else 0
            b = prev[i]
            c = prev[i - ch] if i >= ch else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, ch, rows


def blur(path):
    w, h, ch, rows = read_png(path)
    if ch != 4:
        sys.exit("%s: no alpha channel (render with --no-background)" % path)
    alpha = [[r[x * 4 + 3] for x in range(w)] for r in rows]
    lum = [[0.2126 * r[x * 4] + 0.7152 * r[x * 4 + 1] + 0.0722 * r[x * 4 + 2] for x in range(w)] for r in rows]
    # The row through the centres covers the most pixels (labels lie below the spheres).
    cy = max(range(int(h * 0.75)), key=lambda y: sum(1 for a in alpha[y] if a > 128))
    runs, x = [], 0
    while x < w:
        if alpha[cy][x] > 128:
            s = x
            while x < w and alpha[cy][x] > 128:
                x += 1
            runs.append((s, x))
        x += 1
    k, energies = 4, []
    for s, e in runs:
        cx, r = (s + e - 1) / 2.0, (e - s) / 2.0 * 0.7
        x0, y0, n = int(cx - r), int(cy - r), int(2 * r) // k
        if n < 3 or y0 < 0 or y0 + n * k > h:
            sys.exit("%s: sphere at x=%d too small or cut off" % (path, cx))
        g = [[sum(lum[y0 + j * k + b][x0 + i * k + a] for b in range(k) for a in range(k)) / (k * k) for i in range(n)] for j in range(n)]
        total, count = 0.0, 0
        for j in range(1, n - 1):
            for i in range(1, n - 1):
                px, py = x0 + i * k + k / 2.0, y0 + j * k + k / 2.0
                if (px - cx) ** 2 + (py - cy) ** 2 > (r - k) ** 2:
                    continue
                total += abs(4 * g[j][i] - g[j][i - 1] - g[j][i + 1] - g[j - 1][i] - g[j + 1][i])
                count += 1
        energies.append(total / max(count, 1))
    print("spheres=%d energy=%s" % (len(runs), ",".join("%.3f" % v for v in energies)))


def main():
    cmd, path = sys.argv[1], sys.argv[2]
    if cmd == "size":
        w, h, _, _ = read_png(path)
        print("%dx%d" % (w, h))
    elif cmd == "white":
        x0, y0, rw, rh = (int(v) for v in sys.argv[3:7])
        low = 255 - (int(sys.argv[7]) if len(sys.argv) > 7 else 8)
        w, h, ch, rows = read_png(path)
        n = 0
        for y in range(max(0, y0), min(h, y0 + rh)):
            for x in range(max(0, x0), min(w, x0 + rw)):
                if all(rows[y][x * ch + c] >= low for c in range(3)):
                    n += 1
        print("white=%d" % n)
    elif cmd == "blur":
        blur(path)
    elif cmd == "blocks":
        n = int(sys.argv[3])
        w, h, ch, rows = read_png(path)
        out = []
        for by in range(0, h, n):
            for bx in range(0, w, n):
                ys, xs = range(by, min(h, by + n)), range(bx, min(w, bx + n))
                count = len(ys) * len(xs)
                out.append([round(sum(rows[y][x * ch + c] for y in ys for x in xs) / count, 2) for c in range(ch)])
        print(json.dumps(out))
    else:
        sys.exit("png_tool.py: unknown command " + cmd)


if __name__ == "__main__":
    main()
