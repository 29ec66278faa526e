// A latitude and longitude as the readouts show them: "47.376900° N, 8.541700° E" (6 decimals:
// 0.1 m).
export function formatLatLon({ lat, lon }) {
  return `${Math.abs(lat).toFixed(6)}\u00b0 ${lat >= 0 ? 'N' : 'S'}, ${Math.abs(lon).toFixed(6)}\u00b0 ${lon >= 0 ? 'E' : 'W'}`;
}
