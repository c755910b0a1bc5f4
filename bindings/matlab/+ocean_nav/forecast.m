function field = forecast(truth, kind, varargin)
%OCEAN_NAV.FORECAST A forecast derived from the field TRUTH (ocean_nav_field_new_forecast):
%KIND 'persistence' (the snapshot at issue_time_s), 'lag' (lag_s earlier), 'smoothed'
%(Gaussian over smoothing_scale_m) or 'eddies' (random divergence-free eddies of
%eddy_amplitude_mps and eddy_length_scale_m, seeded), with name-value overrides of
%ocean_nav.forecast_options. Give it to ocean_nav.rollout as its FORECAST argument:
%   f = ocean_nav.forecast(truth, 'eddies', 'eddy_amplitude_mps', 0.2);
%   [track, summary] = ocean_nav.rollout(truth, mission, 'ilqr_mpc', f);
options = ocean_nav.forecast_options(kind, varargin{:});
out = libpointer('voidPtrPtr');
status = calllib('ocean_nav', 'ocean_nav_field_new_forecast', truth.Pointer, options, out);
ocean_nav.check(status, 'ocean_nav_field_new_forecast');
field = ocean_nav.Field(out.Value, options);
end
