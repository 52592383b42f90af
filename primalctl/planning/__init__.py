"""Planning a team's moves from preferences: the PIBT shield (``shield``: one step at a time, under the collision
model), the LaCAM search over whole plans and its LNS refinement (``lacam``), and the rankers and policies eval
assembles from them (``shielded``). ``core`` keeps worlds, the environment and the collision model."""
