#!/usr/bin/env python3
"""The live preview in Firefox, driven through WebDriver BiDi (Firefox's own remote protocol: no
geckodriver, which Debian does not package). Starts `lustre watch --serve` on a small scene,
opens the page in headless Firefox and checks, reading the page's #readout:

- the page is pushed to (`data-transport` is `events`), shows the image and the probe's floats;
- keyboard only: Tab reaches the exposure slider, ArrowRight moves it, `+` adds half a stop, and
  the canvas colour follows;
- a parameter slider moved with the keyboard re-renders (the watch prints `slider: --set …`
  and rebuilds that material alone), and the page shows the flag to copy;
- every Tab stop has an accessible name (the page's own `a11yCheck`);
- the watch ends: the page says it stopped.

    python3 benches/preview/firefox_check.py   (after cargo build --release)

`LUSTRE` names the lustre binary (default target/release/lustre), `FIREFOX` the browser
(default firefox-esr). `cargo test --release --test it firefox -- --ignored` runs this.

Prints one line per check and exits 1 if one failed. Python's standard library only (the
WebSocket client is the few lines below)."""

import base64, json, os, socket, struct, subprocess, sys, tempfile, time

SCENE = """
return {
  film = { width = 40, height = 30, spp = 4 },
  camera = { origin = {0, 1, 4}, target = {0, 0, 0}, fov = 40 },
  lights = { { type = "constant", radiance = {0.05, 0.2, 0.4} } },
  materials = { steel = { type = "microfacet", alpha_u = 0.05, alpha_v = 0.3 },
                paint = { type = "lambert", reflectance = {0.6, 0.5, 0.4} } },
  shapes = { { type = "sphere", material = "steel", radius = 0.7 },
             { type = "rectangle", material = "paint",
               to_world = { { scale = {4, 4, 1} }, { rotate = {1, 0, 0, -90} }, { translate = {0, -0.7, 0} } } } },
}"""


class Ws:
    """A minimal WebSocket client (RFC 6455: text frames, client masking)."""

    def __init__(self, host, port, path):
        self.s = socket.create_connection((host, port), timeout=30)
        key = base64.b64encode(os.urandom(16)).decode()
        self.s.sendall(
            f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n".encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.s.recv(1)
        assert b" 101 " in head.split(b"\r\n")[0], head
        self.next_id = 0

    def send(self, text):
        data = text.encode()
        n = len(data)
        hdr = bytes([0x81]) + (bytes([0x80 | n]) if n < 126 else
                               bytes([0x80 | 126]) + struct.pack(">H", n) if n < 65536 else
                               bytes([0x80 | 127]) + struct.pack(">Q", n))
        mask = os.urandom(4)
        self.s.sendall(hdr + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def _read(self, n):
        buf = b""
        while len(buf) < n:
            chunk = self.s.recv(n - len(buf))
            if not chunk:
                raise EOFError
            buf += chunk
        return buf

    def recv(self):
        msg = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            payload = self._read(n)
            msg += payload
            if b0 & 0x80:
                return msg.decode()

    def call(self, method, params):
        self.next_id += 1
        mid = self.next_id
        self.send(json.dumps({"id": mid, "method": method, "params": params}))
        while True:
            m = json.loads(self.recv())
            if m.get("id") == mid:
                if m.get("type") == "error":
                    raise RuntimeError(f"{method}: {m}")
                return m["result"]


def main():
    d = tempfile.mkdtemp()
    with open(os.path.join(d, "scene.lua"), "w") as f:
        f.write(SCENE)
    exe = os.environ.get("LUSTRE", "target/release/lustre")
    watch = subprocess.Popen([exe, "watch", os.path.join(d, "scene.lua"), "-o",
                              os.path.join(d, "out.exr"), "--serve", "0"],
                             stdout=subprocess.PIPE, text=True)
    lines = []

    def wait_for(text, secs=30):
        end = time.time() + secs
        while time.time() < end:
            line = watch.stdout.readline()
            lines.append(line.rstrip())
            if text in line:
                return line
        raise RuntimeError(f"no {text!r}: {lines}")

    addr = wait_for("serving the preview at").split("http://")[1].strip().rstrip("/")
    wait_for("done: 4 spp")
    profile = os.path.join(d, "profile")
    os.mkdir(profile)
    port = 9300 + os.getpid() % 500
    ff = subprocess.Popen([os.environ.get("FIREFOX", "firefox-esr"), "--headless", "--no-remote", "--profile", profile,
                           "--remote-debugging-port", str(port), "--window-size", "1200,1000"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    failed = 0

    def check(name, ok, detail=""):
        nonlocal failed
        failed += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {name}" + (f": {detail}" if detail else ""))

    try:
        for _ in range(100):
            try:
                ws = Ws("127.0.0.1", port, "/session")
                break
            except (ConnectionRefusedError, AssertionError, OSError):
                time.sleep(0.2)
        ws.call("session.new", {"capabilities": {}})
        ctx = ws.call("browsingContext.getTree", {})["contexts"][0]["context"]

        def js(expr):
            r = ws.call("script.evaluate", {"expression": expr, "target": {"context": ctx},
                                            "awaitPromise": True})
            return r["result"].get("value")

        def until(expr, secs=10):
            end = time.time() + secs
            while time.time() < end:
                v = js(expr)
                if v:
                    return v
                time.sleep(0.1)
            return None

        def keys(*ks):
            acts = []
            for k in ks:
                acts += [{"type": "keyDown", "value": k}, {"type": "keyUp", "value": k}]
            ws.call("input.performActions", {"context": ctx, "actions": [
                {"type": "key", "id": "kb", "actions": acts}]})

        ws.call("browsingContext.navigate", {"context": ctx, "url": f"http://{addr}/?probe=0,0",
                                             "wait": "complete"})
        ua = js("navigator.userAgent")
        check("Firefox runs the page", "Firefox" in (ua or ""), ua)
        shown = until("document.getElementById('image').dataset.width === '40' && readout.dataset.display")
        check("image and probe", bool(shown), f"display {shown}")
        check("pushed by /events", js("readout.dataset.transport") == "events", js("readout.dataset.transport"))
        lin = js("readout.dataset.linear")
        check("probe shows the sky's floats", lin is not None and [round(float(x), 6) for x in lin.split(",")] == [0.05, 0.2, 0.4], lin)
        # Keyboard only: Tab from the start of the page to the exposure slider, then keys.
        js("document.activeElement.blur(); window.focus(); 1")
        tabs = 0
        while tabs < 10 and js("document.activeElement.id") != "exposure":
            keys("\ue004")  # Tab
            tabs += 1
        check("Tab reaches the exposure slider", js("document.activeElement.id") == "exposure", f"{tabs} tabs")
        before = js("readout.dataset.display")
        keys("\ue014")  # ArrowRight
        e1 = js("readout.dataset.exposure")
        keys("+")
        e2 = js("readout.dataset.exposure")
        after = js("readout.dataset.display")
        check("ArrowRight and + move the exposure", e1 == "0.5" and e2 == "1", f"{e1}, {e2}")
        check("the canvas follows the exposure", before != after, f"{before} → {after}")
        # A parameter slider, by keyboard: focus it, press End (its maximum).
        js("document.querySelector('[data-path=\"materials.steel.alpha_u\"] input[type=range]').focus(); 1")
        keys("\ue010")  # End
        line = wait_for("slider: --set materials.steel.alpha_u=")
        flag = until("document.getElementById('set-line').textContent")
        check("a parameter slider by keyboard re-renders", "alpha_u=1" in line, line.strip())
        check("the page shows the flag", flag == "--set materials.steel.alpha_u=1", flag)
        rebuilt = wait_for("rebuilt:")
        check("only that material is rebuilt", rebuilt.startswith("rebuilt: material materials.steel ") and "paint" not in rebuilt, rebuilt.strip())
        tip = js("document.querySelector('[data-path=\"materials.steel.alpha_u\"] label').title")
        check("the declared meaning is the tooltip", "roughness" in (tip or ""), tip)
        unnamed = js("a11yCheck(); readout.dataset.unnamed")
        stops = (js("readout.dataset.tabStops") or "").split()
        check("every Tab stop has a name", unnamed == "", f"unnamed: {unnamed!r}")
        need = ["exp-down", "exposure", "exp-up", "mode", "clip", "fit", "one", "compare", "split",
                "png", "view", "copy", "reset"]
        check("every control is a Tab stop", all(c in stops for c in need), " ".join(stops))
        watch.terminate()
        watch.wait()
        stopped = until("document.getElementById('stopped').textContent", 15)
        check("the page says the watch stopped", bool(stopped), stopped)
    finally:
        ff.kill()
        if watch.poll() is None:
            watch.kill()
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
