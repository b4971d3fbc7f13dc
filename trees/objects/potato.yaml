description: potato on the cutting board (class-based strategy order from the tree's decision)
