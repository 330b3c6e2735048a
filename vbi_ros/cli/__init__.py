"""The ``vbi-ros`` command line: one module per subcommand (:mod:`.main`)."""

# the public submodules (imported on use, not here)
__all__ = ["bag", "demo", "main", "modes", "monitor", "play", "plot", "reproduce", "scenario",
           "score", "simulate", "sweep"]
