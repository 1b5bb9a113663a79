# A captured clip cleaned up (smoothing, the ground plane, foot locking within the joint
# limits): clips in, clips out, no images. Below pipeline, which runs it as the capture's last
# stage.
geomocap_module(cleanup
  SOURCES clip_cleanup.cc
  PUBLIC_DEPS geomocap::core geomocap::rig geomocap::retarget
  PRIVATE_DEPS geomocap::ik)
