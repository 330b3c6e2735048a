"""The simulation layer: scenarios (:mod:`.scenario`), the stepping simulation
(:mod:`.simulation`) and its sensor models (:mod:`.sensors`)."""

# the public submodules (imported on use, not here)
__all__ = ["budget", "build", "kinds", "pacing", "scenario", "scene", "sensors", "simulation"]
