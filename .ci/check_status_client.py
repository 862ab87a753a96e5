"""Runs the guide's Python status client (the ```python block under "Watching progress
from Python") against a live coordinator: `lbsweep serve sweeps/quick.toml` on a free
loopback port; the snippet must print the sweep's progress line. A worker then completes
the sweep, and every process must exit 0 within its time bound."""
import os
import pathlib
import re
import socket
import subprocess
import sys
import tempfile

target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", "target")) / "release"
text = pathlib.Path("docs/guide.md").read_text()
section = text.split("### Watching progress from Python", 1)[1]
snippet = re.search(r"```python\n(.*?)```", section, re.S).group(1)

s = socket.socket()
s.bind(("127.0.0.1", 0))
port = s.getsockname()[1]
s.close()
endpoint = f"tcp/127.0.0.1:{port}"
out = tempfile.mkdtemp(prefix="lbsweep-ci-status-")
coord = subprocess.Popen([str(target / "lbsweep"), "serve", "sweeps/quick.toml", "--out", out, "--listen", endpoint, "--no-plots"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
procs = [coord]
try:
    line = coord.stdout.readline()
    while line and "serving on" not in line:
        line = coord.stdout.readline()
    if not line:
        sys.exit(f"the coordinator did not start: {coord.stderr.read()}")
    r = subprocess.run([sys.executable, "-c", snippet.replace("tcp/127.0.0.1:7447", endpoint)], capture_output=True, text=True, timeout=60)
    print(r.stdout.strip())
    if r.returncode != 0 or not re.search(r"^quick: \d+/82 runs, .* runs/s, eta .*, \d+ workers$", r.stdout, re.M):
        sys.exit(f"status client failed (exit {r.returncode}):\n{r.stdout}\n{r.stderr}")
    w = subprocess.Popen([str(target / "lbsweep-worker"), "--connect", endpoint, "--threads", "2"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    procs.append(w)
    if w.wait(timeout=300) != 0 or coord.wait(timeout=60) != 0:
        sys.exit(f"the served sweep failed: worker {w.returncode}, coordinator {coord.returncode}: {coord.stderr.read()}")
    print("status client: 1 passed, 0 failed")
finally:
    for p in procs:
        if p.poll() is None:
            p.kill()
            p.wait()
