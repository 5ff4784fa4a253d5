#!/usr/bin/env python3
"""`hyrecro serve` in a real browser (Debian's chromium, headless, software
GL, driven by Playwright's Python package with the system browser): the page
loads, no uncaught page error (console errors of the offline font fetch do
not count), and a screenshot shows the recording, the robot's own colours
in the follow view (leg A teal, leg B purple), which an empty recording
does not give (the deliberate break).

    python3 tests/browser/serve_check.py target/release/hyrecro CLIMB.rrd OUT_DIR

Exits 0 when both checks hold; the screenshots stay in OUT_DIR."""

import colorsys
import os
import subprocess
import sys
import tempfile

from PIL import Image
from playwright.sync_api import sync_playwright

ARGS = [
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]

# Hue bands (degrees) of the robot's colours, as the viewer shades them.
LEG_A = (160.0, 190.0)  # teal, [0, 150, 136]
LEG_B = (255.0, 290.0)  # purple, [150, 90, 200]


# The follow view: the layout's top-left panel (fractions of the page).
FOLLOW_VIEW = (0.0, 0.06, 0.36, 0.53)
# Fewest pixels of each leg's hue that count as the robot.
MIN_PIXELS = (100, 150)


def robot_pixels(png):
    """Pixels of leg A's and leg B's hues in the follow view, saturated
    enough not to be the view's tinted background."""
    img = Image.open(png).convert("RGB")
    w, h = img.size
    x0, y0, x1, y1 = FOLLOW_VIEW
    img = img.crop((int(x0 * w), int(y0 * h), int(x1 * w), int(y1 * h)))
    pixels = img.get_flattened_data() if hasattr(img, "get_flattened_data") else img.getdata()
    counts = [0, 0]
    for r, g, b in pixels:
        h, s, v = colorsys.rgb_to_hsv(r / 255, g / 255, b / 255)
        if s < 0.4 or v < 0.25:
            continue
        hue = 360 * h
        for k, (lo, hi) in enumerate((LEG_A, LEG_B)):
            if lo <= hue <= hi:
                counts[k] += 1
    return counts


def screenshot(binary, rrd, png, port):
    serve = subprocess.Popen(
        [binary, "serve", rrd, "--quiet", "--port", str(port), "--grpc-port", str(port + 1)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = serve.stdout.readline().strip()
        if not url.startswith("http://127.0.0.1:"):
            raise SystemExit(f"hyrecro serve printed no URL: {url!r} {serve.stderr.read()}")
        errors = []
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS, headless=True)
            page = browser.new_page(viewport={"width": 1600, "height": 1000})
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(url, wait_until="load", timeout=60_000)
            page.wait_for_timeout(int(os.environ.get("HYRECRO_BROWSER_WAIT_MS", "40000")))
            page.screenshot(path=png)
            browser.close()
        return url, errors
    finally:
        serve.terminate()
        serve.wait(timeout=10)


def empty_recording(binary, directory):
    """A valid recording without the robot: a climb file's structure alone
    would still show beams; this is nothing but a text log."""
    path = os.path.join(directory, "empty.rrd")
    import rerun as rr  # rerun-sdk, installed by .ci/run

    rec = rr.RecordingStream("hyrecro")
    rec.save(path)
    rec.log("events", rr.TextLog("an empty recording"))
    rec.flush()
    del rec
    return path


def main():
    binary, rrd, out = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(out, exist_ok=True)
    shot = os.path.join(out, "serve.png")
    url, errors = screenshot(binary, rrd, shot, 9190)
    a, b = robot_pixels(shot)
    print(f"{url}: {len(errors)} page errors, robot pixels: leg A {a}, leg B {b} -> {shot}")
    failures = []
    if errors:
        failures.append(f"uncaught page errors: {errors[:3]}")
    if a < MIN_PIXELS[0] or b < MIN_PIXELS[1]:
        failures.append(f"the robot's colours are missing from the page (leg A {a}, leg B {b} pixels)")
    with tempfile.TemporaryDirectory() as tmp:
        empty = empty_recording(binary, tmp)
        broken = os.path.join(out, "serve-empty.png")
        screenshot(binary, empty, broken, 9290)
        ea, eb = robot_pixels(broken)
        print(f"the deliberate break (an empty recording): leg A {ea}, leg B {eb} -> {broken}")
        if ea >= MIN_PIXELS[0] and eb >= MIN_PIXELS[1]:
            failures.append("the check sees the robot in an empty recording: it tells nothing")
    for f in failures:
        print("FAILED:", f)
    print(f"{2 - len(failures[:2])} passed, {min(len(failures), 2)} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
