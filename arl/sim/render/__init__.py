"""Pure-numpy sensors for the ARL simulator: cameras and a bird's-eye view.

The renderer consumes only ``arl.sim.scene`` (StaticScene, FrameState), so the world
and the sensors are developed and tested apart. No OpenGL and no threads: the same
inputs give the same pixels on any machine. Users reach them as ``arl.sensors`` plugins
(the camera sensor is ``arl.sim.camera.Camera``); ``arl.bench.render`` times them
(``kernels``: the same pixels by compiled loops, when numba is installed)
and ``sheet`` draws the contact sheet (``tools/contact_sheet.py``).
"""
