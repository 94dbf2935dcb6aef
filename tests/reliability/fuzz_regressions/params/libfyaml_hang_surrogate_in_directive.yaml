odometry:
  threads: 1
%xí €
