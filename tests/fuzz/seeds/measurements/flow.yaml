body: {height: 170, head_l: 25, waist_line: "36.5"}
# flow style
