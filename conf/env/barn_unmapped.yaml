# BARN with the clutter after mapping: the same course, frame and cameras as env=barn, but the
# overhead map sees only the boundary walls (columns 0 and 29, row 0); the field's cylinders appear
# after mapping as post-map obstacles (the paper's post-map obstacles at BARN's density). They are
# static: mass 0 (immovable, as a Gazebo static model), never the light pushable bodies of randobs.
#   python run.py method=odg_plus_geo env=barn_unmapped env.world=0 episode=barn
defaults:
  - barn
  - _self_
name: barn_unmapped_${.world}
generator:
  mapped: false
