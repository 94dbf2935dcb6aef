# locus::registration — (in progress)
