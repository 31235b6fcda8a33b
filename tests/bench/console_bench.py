#!/usr/bin/python3
"""The operator's console's cost on the master: glxgears on a 4-wall `glcave run`, the
master's frame time (intervals of its swap log, GLCAVE_SWAP_LOG) in three set-ups, run
interleaved so drifts of the machine hit all alike:

  off     glcave run without --console (slaves send no status)
  events  --console, one client reading the live event stream (/events) as a page does,
          from a plain socket (the browser's own CPU left out)
  blank   --console, no client, headless Chromium open on about:blank on the same host
          (what the browser costs the 2 shared cores before it shows anything)
  page    --console, the page open in headless Chromium on the same host

Prints the median and mean frame time per set-up and the ratio to `off`. Never a test.
  tests/bench/console_bench.py [BUILD_DIR] [--runs 5] [--frames 3000] [--no-page]
Needs an X display for glxgears (DISPLAY), chromium + chromium-driver + python3-selenium
for `page`. Network: loopback, group 239.255.72.20, ports 47230-47239 (47231 is the master's journal port: the console uses 47232 on).
"""
import os
import re
import socket
import statistics
import subprocess
import sys
import threading
import time

args = sys.argv[1:]
build = args.pop(0) if args and not args[0].startswith("--") else "build"
runs, frames, with_page = 5, 3000, True
while args:
    a = args.pop(0)
    if a == "--runs":
        runs = int(args.pop(0))
    elif a == "--frames":
        frames = int(args.pop(0))
    elif a == "--no-page":
        with_page = False
    else:
        sys.exit("console_bench: unknown option " + a)
root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
glcave = os.path.join(build, "tools", "glcave")
work = "/tmp/glcave-console-bench-%d" % os.getpid()
os.makedirs(work, exist_ok=True)
template = open(os.path.join(root, "configs", "demo-4wall.json")).read()
cfg = re.sub(r'"group": "[^"]*"', '"group": "239.255.72.20"', template)
cfg = re.sub(r'"port": [0-9]+', '"port": 47230', cfg)
config = os.path.join(work, "cave.json")
open(config, "w").write(cfg)


def run_once(mode, k):
    cmd = [glcave, "run", "--config", config, "--frames", str(frames)]
    if mode != "off":
        cmd += ["--console", "127.0.0.1:%d" % (47232 + k % 8)]
    cmd += ["--", "glxgears"]
    log = open(os.path.join(work, "run-%s-%d.log" % (mode, k)), "w+")
    p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    stop = threading.Event()
    client = None
    if mode != "off":
        url = None
        for _ in range(100):
            log.seek(0)
            m = re.search(r"console at (http://[0-9.:]+/)", log.read())
            if m:
                url = m.group(1)
                break
            time.sleep(0.05)
        if not url:
            sys.exit("console_bench: no console address printed")
        if mode == "events":
            def read_events():
                host, port = url[7:-1].split(":")
                s = socket.create_connection((host, int(port)))
                s.sendall(b"GET /events HTTP/1.1\r\nHost: %s\r\n\r\n" % url[7:-1].encode())
                s.settimeout(0.5)
                while not stop.is_set():
                    try:
                        if not s.recv(65536):
                            break
                    except socket.timeout:
                        pass
                s.close()
            client = threading.Thread(target=read_events)
            client.start()
        elif mode == "page":
            driver.get(url)
    # glcave run's own CPU time (not its children's): with --console, the console thread's.
    hz = os.sysconf("SC_CLK_TCK")
    cpu, t0 = 0.0, time.time()
    while p.poll() is None:
        try:
            f = open("/proc/%d/stat" % p.pid).read().rsplit(")", 1)[1].split()
            cpu = (int(f[11]) + int(f[12])) / hz
        except (OSError, IndexError):
            pass
        time.sleep(0.1)
    wall = time.time() - t0
    stop.set()
    if client:
        client.join()
    logs = "/tmp/glcave-run-%d" % p.pid
    t = [int(line.split()[1]) for line in open(os.path.join(logs, "swap-master.log")) if line.strip()]
    dt = [(b - a) / 1000.0 for a, b in zip(t, t[1:])][100:]  # skip the start
    subprocess.run(["rm", "-rf", logs])
    return dt, cpu / wall


driver = None
modes = ["off", "events"]
if with_page:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    o = webdriver.ChromeOptions()
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,1200"]:
        o.add_argument(a)
    o.binary_location = "/usr/bin/chromium"
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)
    modes += ["blank", "page"]
res = {m: [] for m in modes}
try:
    for k in range(runs):
        for m in modes:
            dt, cpu = run_once(m, k)
            res[m].append((statistics.median(dt), statistics.mean(dt), cpu))
            print("run %d %-6s median %.3f ms, mean %.3f ms (%d frames), glcave run's own CPU %.1f %%"
                  % (k + 1, m, res[m][-1][0], res[m][-1][1], len(dt), 100 * cpu), flush=True)
            if driver:
                driver.get("about:blank")
finally:
    if driver:
        driver.quit()
base_med = statistics.median(r[0] for r in res["off"])
base_mean = statistics.median(r[1] for r in res["off"])
print("\n| set-up | master frame time, median of run medians | ratio | median of run means | ratio | console thread CPU |")
print("|---|---|---|---|---|---|")
for m in modes:
    med = statistics.median(r[0] for r in res[m])
    mean = statistics.median(r[1] for r in res[m])
    cpu = statistics.median(r[2] for r in res[m])
    print("| %s | %.3f ms | %.3f | %.3f ms | %.3f | %.2f %% |" % (m, med, med / base_med, mean, mean / base_mean, 100 * cpu))
spread = [r[0] for r in res["off"]]
print("\nrun-to-run range of 'off' medians: %.3f .. %.3f ms" % (min(spread), max(spread)))
