"""The recipe a live drag's preview solves (pure logic).

A live step re-solves with a Deformer kept for the drag (warm-started from the previous step,
positions only). Its nodes are the first ``nodes`` of the engine's seeded sample (a partial
Fisher-Yates shuffle: a smaller count takes a prefix of the same draw), so a preview with as many
nodes as the edit has exactly the release's nodes, and every handle constrains the nodes it will
constrain on release. With 4,096 of the edit's 16,384 the handles' balls held a quarter of them,
and the release then differed visibly from the preview: on the shared captures (bench/
live_preview_gap.py), the largest gap between the preview at the end of a drag and the release
was 23 % (guitar) and 25 % (donut) of the drag's largest displacement; with the edit's own nodes
it is 17 % and 3 %, the 95th percentile 5.8 % and 2.1 % (from 7.6 % and 5.0 %), for about 1.7 times
the solve time of a step. So the preview uses up to :data:`LIVE_NODES` nodes (the edit's default):
all of the edit's unless it asks for more, or the artist lowers *Live Nodes* for speed.
"""

LIVE_NODES, LIVE_ITERATIONS = 16384, 4


def live_recipe(recipe, live_nodes=LIVE_NODES, live_iterations=LIVE_ITERATIONS):
    """The recipe a live preview solves: at most ``live_nodes`` nodes and ``live_iterations`` iterations."""
    coarse = dict(recipe)
    coarse["nodes"] = min(int(recipe["nodes"]), int(live_nodes))
    coarse["iterations"] = min(int(recipe["iterations"]), int(live_iterations))
    return coarse
