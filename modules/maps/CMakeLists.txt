# locus::maps — (in progress)
