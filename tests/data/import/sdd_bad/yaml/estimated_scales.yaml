scene:
   clip:
      scale: abc
