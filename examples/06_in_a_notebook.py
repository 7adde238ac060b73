"""A maneuver in a Jupyter notebook: its plots and its scene, from one result.

Each `# %%` line starts a notebook cell (open this file as a notebook with Jupytext, or run its
cells in VS Code). In a notebook `result.plot()` draws the tension, the normal forces, the rod
angles and the altitudes, and `result.show()` plays the explorer's scene inline (tether coloured
by tension, force arrows, atmosphere shells, play and time scrub) with no server running. Run as a
script, it saves the figure and writes the scene to an HTML file that any browser opens offline.
"""

# %%
import tempfile
from pathlib import Path

from tetherviz import load_preset, simulate

result = simulate(load_preset("teach-jupiter-bending"))
print(result.summary.outcome, f"F_max {result.summary.max_tension_N:.0f} N")

# %%
figure = result.plot()  # a notebook shows it below the cell
figure_path = Path(tempfile.gettempdir()) / "tetherviz-jupiter-bending.png"
figure.savefig(figure_path, dpi=100)
print(f"plots saved to {figure_path}")

# %%
scene = result.show()  # inline in a notebook; a script gets the path of an offline HTML file
print(f"scene written to {scene}" if scene else "scene shown above")
