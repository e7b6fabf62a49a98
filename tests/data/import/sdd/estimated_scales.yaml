# test scales (metres per pixel), OpenTraj layout
deathCircle:
   video0:
      scale: 0.05
      certainty: 1.0
   video1:
      scale: 0.05
      certainty: 1.0
