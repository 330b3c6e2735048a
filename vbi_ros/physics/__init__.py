"""Pure physics: numpy/scipy only. Nothing here imports ROS or the simulation layers."""

# the public submodules (imported on use, not here)
__all__ = ["ambient", "beam", "crack", "crossing", "damage", "environment", "exact", "fe",
           "mesh_size", "modal_basis", "newmark", "presets", "roughness", "solver", "static", "traffic",
           "vehicles"]
