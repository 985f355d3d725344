"""Search of the design parameters for a deployment: the smallest worst-case tracking error over
the robustness set with no constraint violation, by a seeded Optuna search (``search``), written
back as a spec (``spec_text``) that ``verify`` then checks."""
