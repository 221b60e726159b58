#!/usr/bin/env python3
"""Byte-for-byte comparison of what two `myoface` binaries write on the same inputs.

A refactoring must not change what users get: this runs both binaries on the same cases
and compares every output byte for byte — the CSV record, the landmark CSV, the FAP file,
the datagrams of each UDP protocol (caught on loopback sockets, in order), the preview PNG
and the `eval-solver` tables. The only bytes masked are the ones that carry the wall
clock: an OSC bundle's timetag and the OpenSeeFace packet's time field.

  tools/compare-outputs.py OLD_BINARY NEW_BINARY [--data DIR] [--image PNG]

OLD_BINARY is e.g. a build of the merge base (git worktree add /tmp/base <commit>; build
it there). Exit status 0 = identical, 1 = a difference (each one is printed), 2 = usage.
"""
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..",
                                                   "shared", "data", "real-expressions"))
    ap.add_argument("--image", default="/usr/lib/python3/dist-packages/skimage/data/astronaut.png")
    a = ap.parse_args()
    cases = []
    files = sorted(glob.glob(os.path.join(a.data, "*.csv")))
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
    if os.path.exists(a.image):
        cases.append(("image", ["--input", a.image, "--record", "rec.csv", "--fap", "out.fap",
                                "--preview", ".", "--preview-every", "1"], True))
    diffs = 0
    for title, args, udp in cases:
        results = []
        for binary in (a.old, a.new):
            with tempfile.TemporaryDirectory() as d:
                results.append(run_case(os.path.abspath(binary), args, d, udp))
        (old, old_err), (new, new_err) = results
        for key in sorted(set(old) | set(new)):
            if old.get(key) != new.get(key):
                diffs += 1
                print(f"DIFF {title}: {key} ({len(old.get(key, b''))} vs {len(new.get(key, b''))} bytes)")
        print(f"{title}: {len(old)} outputs compared")
        if old["exit status"] != b"0":
            print(f"  (old exit {old['exit status'].decode()}: {old_err.strip()[-300:]})")
    for extra in (["--draws", "40", "--noise", "0,1"], ["--draws", "40", "--video"]):
        outs = [subprocess.run([os.path.abspath(b), "eval-solver", *extra], capture_output=True,
                               timeout=900).stdout for b in (a.old, a.new)]
        same = outs[0] == outs[1]
        diffs += 0 if same else 1
        print(f"eval-solver {' '.join(extra)}: {'identical' if same else 'DIFF'}")
    if files:
        os.unlink(seq_path)
    print("identical" if diffs == 0 else f"{diffs} difference(s)")
    return 0 if diffs == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
