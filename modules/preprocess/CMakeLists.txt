# locus::preprocess — (in progress)
