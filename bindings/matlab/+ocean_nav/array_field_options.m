function options = array_field_options(varargin)
%OCEAN_NAV.ARRAY_FIELD_OPTIONS The default options of ocean_nav.Field.from_arrays
%(ocean_nav_array_field_options_default: a lon/lat grid, native resolution, reference at the
%data's centre, strict time span) with name-value overrides, e.g. ('grid', 1) for x/y metres.
ocean_nav.init();
options = ocean_nav.set_fields(ocean_nav_mex('array_field_options_default'), varargin{:});
end
