// Colours shared by the floor view, the speed plot and the legend (and the e2e test's pixel checks).
export const PALETTE = {
  background: '#0e1318',
  floor: '#131a21',
  gridMinor: '#1b242d',
  gridMajor: '#26323d',
  label: '#6f8191',
  curve: '#4cc9f0',
  left: '#80ed99',
  right: '#f9a03f',
  waypoint: '#e6edf3',
  waypointText: '#0e1318',
  selected: '#ffd166',
  robot: 'rgba(230, 237, 243, 0.55)',
  limit: '#ef476f',
  target: '#4cc9f0',
} as const;
