"""The sorting task's actions, apart from its simulation: naming them needs no MuJoCo (the
service registers the demo sorting agent with these names and never imports the simulator)."""

GRAB, DROP, MOVE_RIGHT, MOVE_LEFT = 0, 1, 2, 3
ACTIONS = ("grab", "drop", "move right", "move left")
