# Retargeting: a clip on one skeleton played by another (thesis-independent; issue "retargeting").
geomocap_module(retarget
  SOURCES retarget.cc auto_map.cc foot_lock.cc
  PUBLIC_DEPS geomocap::core geomocap::rig)
