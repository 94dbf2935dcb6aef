# locus::eval — (in progress)
