# locus::io — (in progress)
