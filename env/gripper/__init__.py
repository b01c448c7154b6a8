"""The gripper suite of Watch-Try-Learn (paper appendix A): scene, objects, tasks, expert."""
