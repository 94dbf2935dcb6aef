# locus::odometry — (in progress)
