"""State the interface shows but the .blend does not keep (lost on reload, by design)."""

# splat object name -> the state of its last refinement: "running", "finished", "cancelled"
# or "failed" (the panel's Refine button, and checks of the modal flow, read it).
REFINE_STATES = {}
