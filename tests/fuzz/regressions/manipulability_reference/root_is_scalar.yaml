urdf:_ÿÿÿÿÿÿÿ base
