"""State the interface shows but the .blend does not keep (lost on reload, by design)."""

# splat object name -> the state of its last refinement: "running", "finished", "cancelled"
# or "failed" (the panel's Refine button, and checks of the modal flow, read it).
REFINE_STATES = {}

# names of the splat objects in Live mode: a mode of the session, so Undo never switches it
LIVE_OBJECTS = set()

# splat object name -> {"state": what the last live tick did ("starting", "live", "releasing",
# "full", "failed"), "steps": times of the recent live steps, "message": the failure}
LIVE_STATUS = {}
