#!/usr/bin/env python3
"""Byte-for-byte comparison of what two `myoface` binaries write on the same inputs.

A refactoring must not change what users get: this runs both binaries on the same cases
and compares every output byte for byte — the CSV record, the landmark CSV, the FAP file,
the datagrams of each UDP protocol (caught on loopback sockets, in order), the preview PNG
and the `eval-solver` tables. The only bytes masked are the ones that carry the wall
clock: an OSC bundle's timetag and the OpenSeeFace packet's time field.

  tools/compare-outputs.py OLD_BINARY NEW_BINARY [--data DIR] [--image PNG]
  tools/compare-outputs.py --write-digest FILE BINARY
  tools/compare-outputs.py --check-digest FILE BINARY

OLD_BINARY is e.g. a build of the merge base (git worktree add /tmp/base <commit>; build
it there). The digest forms keep the outputs' SHA-256 in a file instead of a second
binary: tests/golden/outputs.sha256 holds them for main, and CI's native stage checks the
build against it (test `outputs_match_golden_digest`), so a change of what users get is a
change of that file, reviewed in its commit. Write it again only when an output is meant
to change. Exit status 0 = identical, 1 = a difference (each one is printed), 2 = usage,
77 = the development data is missing (--check-digest: the test is skipped).
"""
import hashlib
import argparse
import glob
import os
import socket
import subprocess
import sys
import tempfile
import threading

PROTOCOLS = ["myoface", "vmc", "openseeface", "ifacialmocap"]


def mask(protocol, datagram):
    """Zeroes the wall-clock bytes of one datagram (everything else is compared)."""
    b = bytearray(datagram)
    if b.startswith(b"#bundle\0") and len(b) >= 16:
        b[8:16] = b"\0" * 8  # OSC timetag
    if protocol == "openseeface" and len(b) >= 8:
        b[0:8] = b"\0" * 8  # double: the packet's time
    return bytes(b)


class Catcher:
    """Collects the datagrams sent to one loopback port."""

    def __init__(self, protocol):
        self.protocol = protocol
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.got = []
        self.stop = False
        self.thread = threading.Thread(target=self.loop, daemon=True)
        self.thread.start()

    def loop(self):
        while not self.stop:
            try:
                self.got.append(mask(self.protocol, self.sock.recv(65536)))
            except socket.timeout:
                pass

    def finish(self):
        self.stop = True
        self.thread.join()
        self.sock.close()
        return self.got


def run_case(binary, args, out_dir, udp):
    catchers = [Catcher(p) for p in PROTOCOLS] if udp else []
    cmd = [binary, "run", "--quiet", *args]
    for c in catchers:
        cmd += ["--udp", f"127.0.0.1:{c.port}", "--protocol", c.protocol]
    res = subprocess.run(cmd, cwd=out_dir, capture_output=True, text=True, timeout=600)
    outputs = {"exit status": str(res.returncode).encode()}
    for c in catchers:
        outputs[f"udp {c.protocol}"] = b"\n--datagram--\n".join(c.finish())
    for name in sorted(os.listdir(out_dir)):
        with open(os.path.join(out_dir, name), "rb") as f:
            outputs[name] = f.read()
    return outputs, res.stderr


def cases_for(data, image):
    """The run cases, and the temporary landmark sequence to delete afterwards (or None)."""
    cases = []
    seq_path = None
    files = sorted(glob.glob(os.path.join(data, "*.csv")))
    files = [f for f in files if not f.endswith("labels.csv")]
    if files:
        with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as seq:
            # One sequence of the photos' landmarks, renumbered as consecutive frames.
            header = None
            for k, f in enumerate(files):
                lines = open(f).read().splitlines()
                header = header or lines[0]
                if k == 0:
                    seq.write(header + "\n")
                seq.write(f"{k}," + lines[1].split(",", 1)[1] + "\n")
            seq_path = seq.name
        common = ["--landmarks", seq_path, "--record", "rec.csv", "--record-landmarks",
                  "lmk.csv", "--fap", "out.fap"]
        cases.append(("landmark sequence", common, True))
        cases.append(("landmark sequence, calibrated, eq4", common + [
            "--calibrate-neutral", "5", "--method", "eq4", "--smoothing", "off"], True))
        cases.append(("landmark sequence, pipelined", common + ["--threads", "2"], True))
    if os.path.exists(image):
        cases.append(("image", ["--input", image, "--record", "rec.csv", "--fap", "out.fap",
                                "--preview", ".", "--preview-every", "1"], True))
    return cases, seq_path


EVAL_SOLVER = (["--draws", "40", "--noise", "0,1"], ["--draws", "40", "--video"])


def collect(binary, cases):
    """Every output of `binary` on the cases: {"title: output": bytes}, and notes to print."""
    got = {}
    notes = []
    for title, args, udp in cases:
        with tempfile.TemporaryDirectory() as d:
            outputs, err = run_case(os.path.abspath(binary), args, d, udp)
        for key, value in outputs.items():
            got[f"{title}: {key}"] = value
        if outputs["exit status"] != b"0":
            notes.append(f"{binary} on {title}: exit {outputs['exit status'].decode()}: "
                         f"{err.strip()[-300:]}")
    for extra in EVAL_SOLVER:
        got["eval-solver " + " ".join(extra)] = subprocess.run(
            [os.path.abspath(binary), "eval-solver", *extra], capture_output=True,
            timeout=900).stdout
    return got, notes


def read_digest(path):
    digest = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if line and not line.startswith("#"):
                h, name = line.split("  ", 1)
                digest[name] = h
    return digest


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("binaries", nargs="+", help="OLD NEW, or one BINARY with a digest option")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..",
                                                   "shared", "data", "real-expressions"))
    ap.add_argument("--image", default="/usr/lib/python3/dist-packages/skimage/data/astronaut.png")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--write-digest", metavar="FILE")
    g.add_argument("--check-digest", metavar="FILE")
    a = ap.parse_args()
    digest_mode = a.write_digest or a.check_digest
    if len(a.binaries) != (1 if digest_mode else 2):
        ap.error("give OLD NEW, or one BINARY with --write-digest/--check-digest")
    if digest_mode and not os.path.exists(os.path.join(a.data, "labels.csv")):
        print(f"compare-outputs: no development data at {a.data}: nothing to compare")
        return 77
    if digest_mode and not os.path.exists(a.image):
        print(f"compare-outputs: no image at {a.image} (python3-skimage): nothing to compare")
        return 77
    cases, seq_path = cases_for(a.data, a.image)
    try:
        runs = [collect(b, cases) for b in a.binaries]
    finally:
        if seq_path:
            os.unlink(seq_path)
    for _, notes in runs:
        for n in notes:
            print("  (" + n + ")")
    if a.write_digest:
        got = runs[0][0]
        tmp = a.write_digest + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write("# SHA-256 of what `myoface run` and `eval-solver` write on the cases of\n"
                    "# tools/compare-outputs.py (development landmarks, the astronaut photo);\n"
                    "# written by tools/compare-outputs.py --write-digest, checked in CI.\n")
            for name in sorted(got):
                f.write(f"{hashlib.sha256(got[name]).hexdigest()}  {name}\n")
        os.replace(tmp, a.write_digest)
        print(f"{len(got)} outputs written to {a.write_digest}")
        return 0
    if a.check_digest:
        want = read_digest(a.check_digest)
        have = {k: hashlib.sha256(v).hexdigest() for k, v in runs[0][0].items()}
        diffs = [k for k in sorted(set(want) | set(have)) if want.get(k) != have.get(k)]
        for k in diffs:
            state = "missing" if k not in have else "new" if k not in want else "changed"
            print(f"DIFF {k}: {state}")
        if diffs:
            print(f"{len(diffs)} of {len(want)} outputs differ from {a.check_digest}. If that "
                  f"is meant, write it again: tools/compare-outputs.py --write-digest "
                  f"{a.check_digest} BUILD/tools/myoface, and say why in the commit.")
            return 1
        print(f"identical: {len(have)} outputs")
        return 0
    (old, _), (new, _) = runs
    diffs = 0
    for key in sorted(set(old) | set(new)):
        if old.get(key) != new.get(key):
            diffs += 1
            print(f"DIFF {key} ({len(old.get(key, b''))} vs {len(new.get(key, b''))} bytes)")
    print(f"{len(old)} outputs compared")
    print("identical" if diffs == 0 else f"{diffs} difference(s)")
    return 0 if diffs == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
