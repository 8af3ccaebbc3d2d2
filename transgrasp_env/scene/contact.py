"""Who touches whom: the contact bits shared by the robot file and the scene builder.

A pair of geoms collides when (contype₁ & conaffinity₂) or (contype₂ & conaffinity₁).
Robot geoms have contype 2 and conaffinity 0 (see `assets/pr2/pr2.xml`): they touch the
table and the objects, never each other and never the floor. World geoms (table top,
object collision pieces) accept both the world and the robot.
"""

ROBOT_CONTYPE = 2
WORLD_CONTYPE = 1
WORLD_CONAFFINITY = 1 | ROBOT_CONTYPE
COLLISION_GROUP = 3  # hidden from every camera
VISUAL_GROUP = 2
