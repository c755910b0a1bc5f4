function o = obstacle(shape, varargin)
%OCEAN_NAV.OBSTACLE An obstacle (counts as land) for ocean_nav.Field.analytic; concatenate
%several into a struct array: [ocean_nav.obstacle(...), ocean_nav.obstacle(...)].
%   o = ocean_nav.obstacle('circle', center_x_m, center_y_m, radius_m)
%   o = ocean_nav.obstacle('rectangle', min_x_m, min_y_m, max_x_m, max_y_m)
o = struct('shape', int32(0), 'center_x_m', 0, 'center_y_m', 0, 'radius_m', 0, ...
    'min_x_m', 0, 'min_y_m', 0, 'max_x_m', 0, 'max_y_m', 0);
switch lower(shape)
    case 'circle'
        o.shape = int32(0);                                % OCEAN_NAV_OBSTACLE_SHAPE_CIRCLE
        [o.center_x_m, o.center_y_m, o.radius_m] = varargin{1:3};
    case 'rectangle'
        o.shape = int32(1);                                % OCEAN_NAV_OBSTACLE_SHAPE_RECTANGLE
        [o.min_x_m, o.min_y_m, o.max_x_m, o.max_y_m] = varargin{1:4};
    otherwise
        error('ocean_nav:INVALID_ARGUMENT', 'obstacle shape is ''circle'' or ''rectangle''');
end
end
