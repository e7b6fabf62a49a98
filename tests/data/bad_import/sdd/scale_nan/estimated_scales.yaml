scene:
   clip:
      scale: .nan
      certainty: 1.0
