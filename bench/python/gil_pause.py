#!/usr/bin/python3
"""The longest pause of a busy Python thread while another builds a pyramid and renders an X-ray.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python/gil_pause.py [--held]

waveletsplat runs vtkAlgorithm::Update with the GIL released (waveletsplat._unlocked); --held
swaps in VTK 9.1's own Update, which holds the GIL for each C++ call. Prints the longest gap
between two iterations of the busy thread and the work's seconds (160^3 pyramid, one 1024^2
X-ray); measured 9-16 ms released against 160-220 ms held on this 2-core machine.
"""
import sys
import threading
import time

import numpy as np
import waveletsplat
xray_module = sys.modules['waveletsplat.xray']  # the module (the package's xray is the function)

if '--held' in sys.argv:
    xray_module._update = lambda algorithm: algorithm.Update()
volume = np.random.default_rng(4).random((160, 160, 160), dtype=np.float32)
done = threading.Event()


def work():
    waveletsplat.Pyramid(volume, (1, 1, 1)).xray((0.3, 0.4, 0.87), (0, 1, 0), 1024, 0.0)
    done.set()


worker = threading.Thread(target=work)
t0 = time.perf_counter()
worker.start()
pause, last = 0.0, time.perf_counter()
while not done.is_set():
    now = time.perf_counter()
    pause = max(pause, now - last)
    last = now
worker.join()
print('GIL %s: longest pause of a busy thread %.1f ms while the work took %.2f s'
      % ('held' if '--held' in sys.argv else 'released', 1e3 * pause, time.perf_counter() - t0))
