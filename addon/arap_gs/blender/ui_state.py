"""State the interface shows but the .blend does not keep (lost on reload, by design)."""

# splat object name -> the state of its last refinement: "running", "finished", "cancelled"
# or "failed" (the panel's Refine button, and checks of the modal flow, read it).
REFINE_STATES = {}


# splat object name -> (fraction done, the job's status line) of a Refine that runs: what the
# status bar's and the sidebar's progress bars show (blender/refine_progress.py)
REFINE_PROGRESS = {}


def refining(name):
    """Whether a Refine of the splat object ``name`` runs now (its result is written back when it
    ends, so nothing else may change that splat meanwhile)."""
    return REFINE_STATES.get(name) == "running"


def refusal_while_refining(name):
    """The message that refuses an edit of ``name`` while it is refined, or None."""
    if not refining(name):
        return None
    return f"{name!r} is being refined: wait until Refine finishes or press Esc to cancel it, then edit it"

# names of the splat objects in Live mode: a mode of the session, so Undo never switches it
LIVE_OBJECTS = set()

# splat object name -> (frame, how it was shown: bridge.timeline BAKED / COARSE / EXACT, seconds) of the
# last frame the timeline showed (blender/timeline.py)
FRAME_SHOWN = {}

# splat object name -> the state of a Bake that runs or ran: {"state": "running" | "finished" |
# "cancelled" | "failed", "done", "total", "elapsed", "message"} (operators/bake.py)
BAKE_STATES = {}

# splat object name -> {"state": what the last live tick did ("starting", "live", "releasing",
# "full", "failed"), "steps": times of the recent live steps, "message": the failure}
LIVE_STATUS = {}
