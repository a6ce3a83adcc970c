# expect: 1 -: file holds no robot (it is empty)
# a robot file with nothing but comments
