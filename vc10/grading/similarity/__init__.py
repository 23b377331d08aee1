"""Who handed in whose code: each task region of every hand-in fingerprinted (``fingerprints``),
read from the class and from reference folders (``handins``), compared pairwise with the
exercise's natural wording weighed down by rarity (``classwide``), and written as similarity.csv
and side-by-side pages (``output``). Similarity is for a person to look at: it never changes a grade."""
