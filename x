{
  "features": [
    {
      "geometry": {
        "coordinates": [
          [
            0.0,
            0.0
          ]
        ],
        "type": "LineString"
      },
      "properties": {
        "end_time_utc": "1970-01-01T00:00:00.000Z",
        "name": "ocean-nav plan",
        "points": 1,
        "role": "route",
        "start_time_utc": "1970-01-01T00:00:00.000Z"
      },
      "type": "Feature"
    },
    {
      "geometry": {
        "coordinates": [
          0.0,
          0.0
        ],
        "type": "Point"
      },
      "properties": {
        "heading_rad": 0.0,
        "index": 0,
        "role": "waypoint",
        "t_s": 0.0,
        "time_utc": "1970-01-01T00:00:00.000Z",
        "turn_rate_radps": 0.0,
        "unix_time_s": 0.0,
        "x_m": 0.0,
        "y_m": 0.0
      },
      "type": "Feature"
    }
  ],
  "type": "FeatureCollection"
}