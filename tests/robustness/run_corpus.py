#!/usr/bin/env python3
"""run_corpus.py — every case of a make_corpus.py corpus through the diffenv CLI, under a time limit and strace.

For each case: `diffenv render MODEL` (or `render --env ENV` and `compare ENV ENV`) at 16x16, 1 sample,
with the Khronos validation layer on (DIFFENV_VALIDATION=1). A case passes when
  - the process ends within --time-limit seconds (else: a hang) and not by a signal (else: a crash);
  - the exit code is 0 or 2 (1 means an internal or Vulkan failure on an input: counted as a failure);
    an "expect" of 0 or 2 in the manifest pins it;
  - exit 2: stderr is exactly one line, "diffenv: error: ...", naming the file under test;
  - exit 0 (render): the output EXR exists and every pixel is finite;
  - strace (-f, every syscall that takes a file name) shows no file opened, created or changed
    outside the allowed places (see allowed_open below), and the decoy files never opened;
  - peak resident memory (wait4 ru_maxrss of the traced tree) stays under --max-rss-mb.
Writes results.tsv and summary.json into --out and prints a summary; exit status 1 on any failure.
Python standard library only.
"""
import argparse
import concurrent.futures
import json
import os
import re
import resource  # noqa: F401  (documents where ru_maxrss comes from)
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time
import zlib

# ----------------------------------------------------------------------------------------- strace parsing

# Syscalls that open, create, execute or change a file: every path they name must be allowed.
OPEN_CLASS = {
    "open", "openat", "openat2", "creat", "execve", "execveat", "truncate", "mknod", "mknodat", "mkdir", "mkdirat",
    "rmdir", "unlink", "unlinkat", "rename", "renameat", "renameat2", "link", "linkat", "symlink", "symlinkat",
    "chmod", "fchmodat", "chown", "lchown", "fchownat", "utime", "utimes", "utimensat", "futimesat", "setxattr",
    "lsetxattr", "removexattr", "lremovexattr", "name_to_handle_at", "mount", "chroot", "swapon", "quotactl",
    "fanotify_mark", "inotify_add_watch",
}
# Which quoted arguments are paths (others are argv, link contents or results).
PATH_ARGS = {"execve": (0,), "execveat": (0,), "readlink": (0,), "readlinkat": (0,), "symlink": (1,), "symlinkat": (1,),
             "rename": (0, 1), "renameat": (0, 1), "renameat2": (0, 1), "link": (0, 1), "linkat": (0, 1),
             "getcwd": ()}

LINE = re.compile(r"^(\d+)\s+(\w+)\((.*)$")
# Known issue (reported, not ours to fix here): OIIO 2.4's PNG reader records libpng errors but returns from
# its error callback, so libpng's default handler also prints "libpng error: ..." to stderr before diffenv's
# own one-line message. Such lines are counted in the summary ("libpng_lines") instead of failing the case;
# --strict-stderr makes them failures.
KNOWN_EXTRA_LINE = re.compile(r"^libpng (error|warning): ")
QUOTED = re.compile(r'"((?:[^"\\]|\\.)*)"(\.\.\.)?')
DIRFD = re.compile(r'(AT_FDCWD|-?\d+)<([^>]*)>,\s*$')
ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "v": "\v", "f": "\f", "\\": "\\", '"': '"'}


def unescape(s):
    out, i = [], 0
    while i < len(s):
        ch = s[i]
        if ch != "\\" or i + 1 >= len(s):
            out.append(ch)
            i += 1
            continue
        nxt = s[i + 1]
        if nxt == "x" and i + 3 < len(s) + 1:
            out.append(chr(int(s[i + 2:i + 4], 16)))
            i += 4
        elif nxt.isdigit():
            j = i + 1
            while j < len(s) and j < i + 4 and s[j] in "01234567":
                j += 1
            out.append(chr(int(s[i + 1:j], 8)))
            i = j
        else:
            out.append(ESCAPES.get(nxt, nxt))
            i += 2
    return "".join(out)


def trace_paths(log, cwd):
    """Yields (pid, syscall, absolute path) for every path argument in an strace -f -y log."""
    with open(log, errors="replace") as f:
        for line in f:
            m = LINE.match(line)
            if not m:
                continue
            pid, call, rest = m.groups()
            if call == "getcwd":
                continue
            wanted = PATH_ARGS.get(call)
            k = 0
            for q in QUOTED.finditer(rest):
                idx = k
                k += 1
                if wanted is not None and idx not in wanted:
                    continue
                if wanted is None and idx > 0:
                    continue
                path = unescape(q.group(1))
                before = rest[:q.start()]
                d = DIRFD.search(before)
                if path.startswith("/"):
                    full = path
                elif d:
                    base = d.group(2)
                    if path == "":  # AT_EMPTY_PATH: the fd itself, opened (and checked) earlier
                        continue
                    full = os.path.join(base, path)
                else:
                    full = os.path.join(cwd, path)
                yield pid, call, os.path.normpath(full)


# ----------------------------------------------------------------------------------------- the allowlist

# System places any process of this program opens: the dynamic linker and libraries, the Vulkan loader's
# ICD and layer manifests, Mesa's driconf, libgcrypt/GnuTLS/SELinux probes pulled in by OIIO's
# dependencies, the time zone, CPU/NUMA topology and overcommit policy for LLVM and lavapipe, DRM device
# probing by the Vulkan loader. Nothing under /home, /root, /tmp, /work or any other data folder.
SYSTEM_PREFIXES = ("/usr/", "/lib/", "/lib64/", "/etc/vulkan/", "/etc/xdg/vulkan/", "/etc/gcrypt/", "/etc/gnutls/",
                   "/proc/self/", "/proc/thread-self/", "/sys/devices/system/cpu/", "/sys/devices/system/node/",
                   "/sys/class/drm/", "/sys/bus/pci/", "/sys/fs/cgroup/", "/dev/dri/")
SYSTEM_FILES = {"/etc/ld.so.cache", "/etc/ld.so.preload", "/etc/drirc", "/etc/localtime", "/etc/selinux/config",
                "/proc/filesystems", "/proc/sys/crypto/fips_enabled", "/proc/sys/vm/overcommit_memory", "/proc/cpuinfo",
                "/proc/meminfo", "/proc/stat", "/dev/dri", "/dev/null", "/dev/urandom",
                "/sys/devices/system/cpu", "/sys/devices/system/node", "/usr", "/lib", "/lib64"}
# Metadata only (stat, statfs, access, readlink: existence and type, never contents) of system folders.
SYSTEM_META_PREFIXES = ("/etc/", "/sys/", "/proc/", "/selinux")
PROC_PID = re.compile(r"^/proc/\d+(/|$)")


def inside(path, root):
    root = root.rstrip("/")
    return path == root or path.startswith(root + "/")


def ancestors(path):
    out = set()
    p = path
    while p not in ("/", ""):
        out.add(p)
        p = os.path.dirname(p)
    out.add("/")
    return out


class Allow:
    def __init__(self, roots, binary, meta_roots):
        self.roots = [os.path.normpath(r) for r in roots]
        self.binary = binary
        self.meta = set()
        for r in list(meta_roots) + self.roots + [binary]:
            self.meta |= ancestors(os.path.normpath(r))

    def system(self, path):
        return path in SYSTEM_FILES or path.startswith(SYSTEM_PREFIXES) or bool(PROC_PID.match(path))

    def open_ok(self, path):
        return self.system(path) or path == self.binary or any(inside(path, r) for r in self.roots)

    def meta_ok(self, path):
        return self.open_ok(path) or path in self.meta or path.startswith(SYSTEM_META_PREFIXES) or path in ("/etc", "/sys", "/proc")


# ----------------------------------------------------------------------------------------- EXR check


def exr_finite(path):
    """(ok, why): every value of a scanline EXR written by diffenv (NO, ZIPS or ZIP; HALF or FLOAT) is finite."""
    data = open(path, "rb").read()
    if data[:4] != b"\x76\x2f\x31\x01":
        return False, "not an OpenEXR file"
    if data[5] & 0x1E:
        return False, "tiled/deep/multipart output (unexpected)"
    at, attrs = 8, {}
    while data[at] != 0:
        name_end = data.index(b"\0", at)
        type_end = data.index(b"\0", name_end + 1)
        size = struct.unpack("<i", data[type_end + 1:type_end + 5])[0]
        attrs[data[at:name_end].decode()] = data[type_end + 5:type_end + 5 + size]
        at = type_end + 5 + size
    at += 1
    chans, c = [], attrs["channels"]
    i = 0
    while c[i] != 0:
        e = c.index(b"\0", i)
        chans.append(struct.unpack("<i", c[e + 1:e + 5])[0])
        i = e + 17
    comp = attrs["compression"][0]
    x0, y0, x1, y1 = struct.unpack("<iiii", attrs["dataWindow"])
    width, height = x1 - x0 + 1, y1 - y0 + 1
    lines = {0: 1, 2: 1, 3: 16}.get(comp)
    if lines is None:
        return False, "compression %d not checked" % comp
    nchunks = (height + lines - 1) // lines
    offsets = struct.unpack("<%dQ" % nchunks, data[at:at + 8 * nchunks])
    sizes = [{1: 2, 2: 4, 0: 4}[t] for t in chans]
    bad = 0
    for k, off in enumerate(offsets):
        n = min(lines, height - k * lines)
        raw_len = n * width * sum(sizes)
        size = struct.unpack("<i", data[off + 4:off + 8])[0]
        blob = data[off + 8:off + 8 + size]
        if size < raw_len:
            t = bytearray(zlib.decompress(blob))
            for j in range(1, len(t)):
                t[j] = (t[j - 1] + t[j] - 128) & 0xFF
            half = (len(t) + 1) // 2
            raw = bytearray(len(t))
            raw[0::2], raw[1::2] = t[:half], t[half:]
        else:
            raw = blob
        p = 0
        for _ in range(n):
            for s, t in zip(sizes, chans):
                fmt = {1: "e", 2: "f", 0: "I"}[t]
                vals = struct.unpack("<%d%s" % (width, fmt), raw[p:p + width * s])
                p += width * s
                bad += sum(1 for v in vals if t != 0 and (v != v or v in (float("inf"), float("-inf"))))
    return bad == 0, "%d non-finite values" % bad


# ----------------------------------------------------------------------------------------- running


class Runner:
    def __init__(self, a):
        self.a = a
        self.diffenv = os.path.realpath(a.diffenv)
        self.corpus = os.path.realpath(a.corpus)
        self.out = os.path.realpath(a.out)
        self.home = os.path.join(self.out, "home")
        self.strace = shutil.which("strace") if not a.no_strace else None
        self.decoys = [os.path.join(self.corpus, n) for n in ("decoy.bin", "decoy.png", "decoy.hdr")]
        self.env = dict(os.environ)
        # A home of its own: the Vulkan loader's user manifests, Mesa's shader cache and the validation
        # layer's cache land here, so the allowlist needs no real home folder (and Mesa never looks up
        # /etc/passwd, which a path-traversal URI might name).
        self.env.update({"HOME": self.home, "XDG_CACHE_HOME": os.path.join(self.home, ".cache"),
                         "XDG_CONFIG_HOME": os.path.join(self.home, ".config"),
                         "XDG_DATA_HOME": os.path.join(self.home, ".local", "share"),
                         "DIFFENV_VALIDATION": os.environ.get("DIFFENV_VALIDATION", "1"),
                         "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", "1")})
        for k in ("XDG_DATA_DIRS", "XDG_CONFIG_DIRS", "VK_ICD_FILENAMES", "VK_DRIVER_FILES", "VK_LAYER_PATH",
                  "MESA_SHADER_CACHE_DIR", "DISPLAY", "WAYLAND_DISPLAY"):
            self.env.pop(k, None)
        os.makedirs(self.home, exist_ok=True)
        self.lock = threading.Lock()

    def run_one(self, name, argv, cwd, trace):
        cmd = list(argv)
        if self.strace:
            cmd = [self.strace, "-f", "-qq", "-y", "-s", "65535", "--seccomp-bpf", "-e", "trace=%file", "-o", trace] + cmd
        start = time.monotonic()
        with open(os.path.join(cwd, name + ".out"), "wb") as so, open(os.path.join(cwd, name + ".err"), "wb") as se:
            p = subprocess.Popen(cmd, cwd=cwd, env=self.env, stdout=so, stderr=se, stdin=subprocess.DEVNULL,
                                 start_new_session=True)
            timed_out = threading.Event()

            def kill():
                timed_out.set()
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            timer = threading.Timer(self.a.time_limit, kill)
            timer.start()
            _, status, usage = os.wait4(p.pid, 0)
            timer.cancel()
            p.returncode = os.waitstatus_to_exitcode(status)
        secs = time.monotonic() - start
        err = open(os.path.join(cwd, name + ".err"), errors="replace").read()
        return {"rc": p.returncode, "hang": timed_out.is_set(), "secs": secs, "rss_mb": usage.ru_maxrss / 1024.0,
                "stderr": err}

    def check_trace(self, trace, case_dir, run_dir, main_real):
        allow = Allow([case_dir, run_dir, self.home, main_real], self.diffenv,
                      [case_dir, run_dir, self.home, self.corpus])
        opened_bad, meta_bad, decoy_meta = [], [], []
        for pid, call, path in trace_paths(trace, run_dir):
            is_decoy = any(path == d for d in self.decoys)
            if call in OPEN_CLASS:
                if is_decoy or not allow.open_ok(path):
                    opened_bad.append("%s(%s)" % (call, path))
            elif is_decoy:
                decoy_meta.append("%s(%s)" % (call, path))
            elif not allow.meta_ok(path):
                meta_bad.append("%s(%s)" % (call, path))
        return opened_bad, meta_bad, decoy_meta

    def control(self):
        """The checker's own test: `render --env DECOY`, checked as if the decoy were outside every allowed
        place, must be reported as an escape. Returns whether it was."""
        run_dir = os.path.join(self.out, "runs", "control")
        empty = os.path.join(self.out, "runs", "control-empty")
        os.makedirs(run_dir, exist_ok=True)
        os.makedirs(empty, exist_ok=True)
        trace = os.path.join(run_dir, "control.strace")
        decoy = os.path.join(self.corpus, "decoy.hdr")
        r = self.run_one("control", [self.diffenv, "render", "--env", decoy, "--size", "8x8", "--samples", "1",
                                     "-o", os.path.join(run_dir, "out.exr")], run_dir, trace)
        opened, _, _ = self.check_trace(trace, empty, run_dir, empty)
        return r["rc"] == 0 and any(decoy in o for o in opened)

    def case(self, row):
        cid, kind, main, expect, group, note = row[:6]
        flags = row[6].split() if len(row) > 6 else []  # extra render flags (e.g. --tint basecolor)
        case_dir = os.path.join(self.corpus, "cases", cid)
        run_dir = os.path.join(self.out, "runs", cid)
        os.makedirs(run_dir, exist_ok=True)
        main_path = os.path.join(case_dir, main)
        main_real = os.path.realpath(main_path)
        size = ["--size", "16x16", "--samples", "1"]
        runs = []
        if kind == "model":
            runs.append(("render", [self.diffenv, "render", main_path] + size + flags +
                         ["-o", os.path.join(run_dir, "out.exr")]))
        else:
            runs.append(("render", [self.diffenv, "render", "--env", main_path] + size +
                         ["-o", os.path.join(run_dir, "out.exr")]))
            runs.append(("compare", [self.diffenv, "compare", main_path, main_path]))
        res = {"id": cid, "kind": kind, "group": group, "expect": expect, "note": note, "problems": [], "runs": []}
        for name, argv in runs:
            trace = os.path.join(run_dir, name + ".strace")
            r = self.run_one(name, argv, run_dir, trace)
            r["name"] = name
            res["runs"].append(r)
            p = res["problems"]
            rc = r["rc"]
            lines = [l for l in r["stderr"].split("\n") if l != ""]
            known = [l for l in lines if KNOWN_EXTRA_LINE.match(l)]
            r["libpng_lines"] = len(known)
            if known and not self.a.strict_stderr:
                lines = [l for l in lines if not KNOWN_EXTRA_LINE.match(l)]
            if r["hang"]:
                p.append("%s: hang (killed after %d s)" % (name, self.a.time_limit))
            elif rc < 0 or rc >= 128:
                p.append("%s: crash (%s)" % (name, "signal %d" % -rc if rc < 0 else "exit %d" % rc))
            elif rc not in (0, 2):
                p.append("%s: exit %d: %s" % (name, rc, " | ".join(lines[-3:])))
            elif expect != "any" and name == "render" and str(rc) != expect:
                p.append("%s: exit %d, expected %s: %s" % (name, rc, expect, " | ".join(lines[-2:])))
            if not r["hang"] and rc == 2:
                if len(lines) != 1:
                    p.append("%s: %d lines on stderr (want 1): %s" % (name, len(lines), " | ".join(lines[:4])))
                elif not lines[0].startswith("diffenv: error: "):
                    p.append("%s: message does not start with 'diffenv: error:': %s" % (name, lines[0]))
                elif os.path.basename(main) not in lines[0]:
                    p.append("%s: message does not name %s: %s" % (name, main, lines[0]))
            if not r["hang"] and rc == 0 and name == "render":
                out = os.path.join(run_dir, "out.exr")
                if not os.path.exists(out):
                    p.append("render: exit 0 but no output")
                else:
                    try:
                        ok, why = exr_finite(out)
                    except Exception as e:  # noqa: BLE001 — a malformed output is a failure, not a crash of this script
                        ok, why = False, "unreadable output: %s" % e
                    if not ok:
                        p.append("render: output not finite: " + why)
            if r["rss_mb"] > self.a.max_rss_mb:
                p.append("%s: peak RSS %.0f MB > %d MB" % (name, r["rss_mb"], self.a.max_rss_mb))
            if self.strace and os.path.exists(trace):
                opened, meta, decoy_meta = self.check_trace(trace, case_dir, run_dir, main_real)
                r["escapes"] = opened
                r["meta_outside"] = meta
                r["decoy_meta"] = decoy_meta
                if opened:
                    p.append("%s: opened outside the allowed places: %s" % (name, ", ".join(opened[:5])))
                if meta:
                    p.append("%s: looked up outside the allowed places: %s" % (name, ", ".join(meta[:5])))
                if not self.a.keep_traces and not opened and not meta:
                    os.remove(trace)
        if not res["problems"] and not self.a.keep_traces:
            shutil.rmtree(run_dir, ignore_errors=True)
        return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--diffenv", required=True)
    ap.add_argument("--corpus", required=True, help="a make_corpus.py output folder")
    ap.add_argument("--out", required=True, help="logs, results.tsv, summary.json")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--time-limit", type=int, default=30, help="seconds per run (default 30)")
    ap.add_argument("--max-rss-mb", type=int, default=1024, help="peak resident memory per run (default 1024)")
    ap.add_argument("--no-strace", action="store_true", help="skip the confinement check")
    ap.add_argument("--keep-traces", action="store_true")
    ap.add_argument("--strict-stderr", action="store_true", help="count libpng's own stderr lines as failures")
    ap.add_argument("--only", help="regex on case ids")
    ap.add_argument("--max-input-mb", type=float, default=0,
                    help="skip cases whose files exceed this many MB in all (0: no limit)")
    ap.add_argument("--sample", type=int, default=1,
                    help="run every Nth bitflip and truncation case (all the hand-made ones always); default 1")
    a = ap.parse_args()

    if not a.no_strace and not shutil.which("strace"):
        print("FAIL: strace is not installed (Debian: strace); it proves confinement. --no-strace skips that.",
              file=sys.stderr)
        return 1
    shutil.rmtree(os.path.join(a.out, "runs"), ignore_errors=True)
    os.makedirs(a.out, exist_ok=True)
    r = Runner(a)
    rows = [l.rstrip("\n").split("\t") for l in open(os.path.join(a.corpus, "manifest.tsv"))][1:]
    if a.only:
        rows = [row for row in rows if re.search(a.only, row[0])]
    if a.max_input_mb > 0:
        def case_mb(row):
            d = os.path.join(a.corpus, "cases", row[0])
            return sum(os.lstat(os.path.join(r, f)).st_size for r, _, fs in os.walk(d) for f in fs) / 1048576.0
        rows = [row for row in rows if case_mb(row) <= a.max_input_mb]
    if a.sample > 1:
        rows = [row for i, row in enumerate(rows) if row[4] not in ("bitflip", "truncation") or i % a.sample == 0]
    t0 = time.monotonic()
    control = r.control() if r.strace else None
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        results = list(ex.map(r.case, rows))
    wall = time.monotonic() - t0

    runs = [x for res in results for x in res["runs"]]
    failed = [res for res in results if res["problems"]]
    count = lambda pred: sum(1 for x in runs if pred(x))
    summary = {
        "inputs": len(results), "runs": len(runs),
        "by_kind": {k: sum(1 for x in results if x["kind"] == k) for k in ("model", "env")},
        "by_group": {g: sum(1 for x in results if x["group"] == g) for g in sorted({x["group"] for x in results})},
        "exit0": count(lambda x: not x["hang"] and x["rc"] == 0),
        "exit2": count(lambda x: not x["hang"] and x["rc"] == 2),
        "exit_other": count(lambda x: not x["hang"] and x["rc"] not in (0, 2) and 0 <= x["rc"] < 128),
        "crashes": count(lambda x: not x["hang"] and (x["rc"] < 0 or x["rc"] >= 128)),
        "hangs": count(lambda x: x["hang"]),
        "escapes": count(lambda x: bool(x.get("escapes"))),
        "lookups_outside": count(lambda x: bool(x.get("meta_outside"))),
        "decoy_lookups": sorted({res["id"] for res in results for x in res["runs"] if x.get("decoy_meta")}),
        "failed_cases": len(failed),
        "libpng_lines": count(lambda x: x.get("libpng_lines", 0) > 0),
        "control_detected": control,
        "max_rss_mb": round(max((x["rss_mb"] for x in runs), default=0), 1),
        "max_secs": round(max((x["secs"] for x in runs), default=0), 2),
        "wall_secs": round(wall, 1),
        "strace": bool(r.strace), "time_limit_s": a.time_limit, "max_rss_limit_mb": a.max_rss_mb,
    }
    with open(os.path.join(a.out, "results.tsv"), "w") as f:
        f.write("id\tkind\tgroup\texpect\trender_rc\tcompare_rc\tsecs\trss_mb\tproblems\tmessage\n")
        for res in results:
            rr = {x["name"]: x for x in res["runs"]}
            msg = rr["render"]["stderr"].strip().split("\n")[-1] if rr["render"]["stderr"].strip() else ""
            f.write("\t".join([res["id"], res["kind"], res["group"], res["expect"], str(rr["render"]["rc"]),
                               str(rr["compare"]["rc"]) if "compare" in rr else "",
                               "%.2f" % sum(x["secs"] for x in res["runs"]), "%.0f" % max(x["rss_mb"] for x in res["runs"]),
                               "; ".join(res["problems"]), msg.replace("\t", " ")]) + "\n")
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    for res in failed:
        print("FAIL: %s (%s): %s" % (res["id"], res["note"], "; ".join(res["problems"])), file=sys.stderr)
    print("corpus: %(inputs)d inputs, %(runs)d runs: exit 0: %(exit0)d, exit 2: %(exit2)d, other exits: %(exit_other)d, "
          "crashes: %(crashes)d, hangs: %(hangs)d, escapes: %(escapes)d, lookups outside: %(lookups_outside)d; "
          "peak RSS %(max_rss_mb).0f MB, slowest run %(max_secs).1f s, %(wall_secs).0f s in all" % summary)
    if summary["decoy_lookups"]:
        print("note: the decoy's metadata (never its contents) was looked up while resolving symlinks in: " +
              ", ".join(summary["decoy_lookups"]))
    if summary["libpng_lines"]:
        print("known issue: libpng printed its own 'libpng error:' line before diffenv's message in %d run(s)"
              % summary["libpng_lines"])
    if control is False:
        print("FAIL: the control run (the decoy opened on purpose) was not detected: the trace check is broken",
              file=sys.stderr)
    ok = not failed and control is not False
    print("all passed" if ok else "%d case(s) FAILED" % len(failed))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
