height: 170
head_l: 25
waist_line: 40
hips: &h 100
hip2: *h
