#!/usr/bin/env python3
"""giv serve over real sockets: whole file, byte ranges (206 + Content-Range), suffix and open
ranges, unsatisfiable range (416), HEAD, keep-alive, the player under /player/, 404, and paths
with '..' refused. Usage: serve_test.py GIV WORK_DIR"""
import http.client
import os
import re
import subprocess
import sys

giv, work = sys.argv[1], sys.argv[2]
data_dir = os.path.join(work, "data")
player_dir = os.path.join(work, "player")
os.makedirs(data_dir, exist_ok=True)
os.makedirs(player_dir, exist_ok=True)
body = bytes((i * 7 + 3) % 256 for i in range(100000))
with open(os.path.join(data_dir, "v.giv"), "wb") as f:
    f.write(body)
with open(os.path.join(player_dir, "index.html"), "w") as f:
    f.write("<html>player</html>")
with open(os.path.join(work, "secret.txt"), "w") as f:
    f.write("outside the served directory")

srv = subprocess.Popen([giv, "serve", data_dir, "--port", "0", "--player", player_dir],
                       stdout=subprocess.PIPE, text=True)
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


try:
    line = srv.stdout.readline()
    port = int(re.search(r"127\.0\.0\.1:(\d+)/", line).group(1))
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)

    def get(path, headers=None, method="GET"):
        c.request(method, path, headers=headers or {})
        r = c.getresponse()
        return r, r.read()

    r, b = get("/v.giv")
    check(r.status == 200 and b == body and r.getheader("Accept-Ranges") == "bytes", "whole file: 200, bytes, Accept-Ranges")
    r, b = get("/v.giv", {"Range": "bytes=10-19"})
    check(r.status == 206 and b == body[10:20] and r.getheader("Content-Range") == "bytes 10-19/100000", "bytes=10-19: 206, Content-Range")
    r, b = get("/v.giv", {"Range": "bytes=-20"})
    check(r.status == 206 and b == body[-20:], "suffix range bytes=-20: the last 20 bytes")
    r, b = get("/v.giv", {"Range": "bytes=99990-"})
    check(r.status == 206 and b == body[99990:], "open range bytes=99990-")
    r, b = get("/v.giv", {"Range": "bytes=99990-200000"})
    check(r.status == 206 and b == body[99990:], "range past the end is clamped")
    r, b = get("/v.giv", {"Range": "bytes=100000-"})
    check(r.status == 416 and r.getheader("Content-Range") == "bytes */100000", "range after the end: 416")
    r, b = get("/v.giv", method="HEAD")
    check(r.status == 200 and b == b"" and r.getheader("Content-Length") == "100000", "HEAD: length, no body")
    r, b = get("/player/")
    check(r.status == 200 and b"player" in b and "text/html" in r.getheader("Content-Type"), "/player/ serves the player's index.html")
    r, b = get("/nothing.giv")
    check(r.status == 404, "missing file: 404")
    for p in ["/../secret.txt", "/%2e%2e/secret.txt", "/player/../../secret.txt"]:
        r, b = get(p)
        check(r.status == 404 and b"outside" not in b, f"{p} refused")
    r, b = get("/v.giv", method="POST")
    check(r.status == 405, "POST: 405")
    c.close()
finally:
    srv.terminate()
    srv.wait()
sys.exit(1 if failures else 0)
