r# en; eprocess:
- min_range: 0.3=      m #  , m on e[ain; eprc2ss:
- min_range: :  ?   :  ?   :   :   ? :       :   :    :  ?   :      ?   :    :   ? :       :   :    :  ?   :      ?   :    :  :	    :  ? epr0.3=        # m,t: mea