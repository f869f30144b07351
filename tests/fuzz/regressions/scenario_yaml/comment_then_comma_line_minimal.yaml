a # c
,  2
