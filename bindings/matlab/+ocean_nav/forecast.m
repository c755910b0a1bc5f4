function field = forecast(truth, kind, varargin)
%OCEAN_NAV.FORECAST A forecast derived from the field TRUTH (ocean_nav_field_new_forecast):
%KIND 'persistence' (the snapshot at issue_time_s), 'lag' (lag_s earlier), 'smoothed'
%(Gaussian over smoothing_scale_m) or 'eddies' (random divergence-free eddies of
%eddy_amplitude_mps and eddy_length_scale_m, seeded), with name-value overrides of
%ocean_nav.forecast_options. The result is an ocean_nav.Field (it keeps the truth alive
%itself); give it to ocean_nav.rollout as its FORECAST argument:
%   f = ocean_nav.forecast(truth, 'eddies', 'eddy_amplitude_mps', 0.2);
%   [track, summary] = ocean_nav.rollout(truth, mission, 'ilqr_mpc', f);
if nargin < 2
    kind = 'persistence';
end
options = ocean_nav.forecast_options(kind, varargin{:});
field = ocean_nav.Field(ocean_nav_mex('field_new_forecast', truth.Handle, options), options);
end
