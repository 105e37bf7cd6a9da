"""meshshot from Python, headless: a PyVista mesh and a trimesh mesh to PNGs, and an orbit to a GIF.

    pip install .  pyvista trimesh pillow
    python examples/python/orbit_gif.py
"""

import meshshot
import pyvista
import trimesh
from PIL import Image

# A PyVista data set, coloured by a point array, to a PNG (no X server, no OpenGL).
sphere = pyvista.Sphere(theta_resolution=120, phi_resolution=60)
sphere["height"] = sphere.points[:, 2]
meshshot.render(sphere, size=(800, 600), color_by="height", cmap="plasma", output="sphere.png")

# A trimesh mesh, an array back: shape (height, width, 3), top row first, as PIL expects.
box = trimesh.creation.box(extents=(1, 2, 3))
image = meshshot.render(box, size=(400, 400), view="iso", color="steelblue")
Image.fromarray(image).save("box.png")

# An orbit of 36 frames around the sphere into an animated GIF.
frames = [Image.fromarray(f) for f in meshshot.frames(sphere, 36, size=(320, 240), color_by="height")]
frames[0].save("orbit.gif", save_all=True, append_images=frames[1:], duration=80, loop=0)
print("wrote sphere.png, box.png, orbit.gif")
