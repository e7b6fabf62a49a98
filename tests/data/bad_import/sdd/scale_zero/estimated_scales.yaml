scene:
   clip:
      scale: 0
      certainty: 1.0
