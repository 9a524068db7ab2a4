"""Whirl direction codes and their names (one map for the analyses and the plots)."""

__all__ = ["FORWARD", "BACKWARD", "MIXED", "WHIRL_NAMES"]

FORWARD, BACKWARD, MIXED = 1, -1, 0
WHIRL_NAMES = {FORWARD: "forward", BACKWARD: "backward", MIXED: "mixed"}
